#include "engine/scene/light_groups.h"

#include "engine/core/types.h"

#include <algorithm>
#include <map>
#include <optional>

namespace rad {
namespace {

bool emits(const Scene& scene, const Polygon& p) { return luminance(scene.materials.at(p.material).luminance) > 0.0; }

std::string nodeName(const Scene& scene, const PunctualLight& light) {
  return light.node >= 0 && static_cast<size_t>(light.node) < scene.nodes.size() ? scene.nodes[light.node].name : "";
}

LightGroup emptyGroup(const std::string& name, std::vector<std::string> members) {
  LightGroup g;
  g.name = name;
  g.members = std::move(members);
  return g;
}

// Each source's group, by index; "sky" is the one source that is neither a light nor a polygon.
class Assignment {
 public:
  Assignment(const Scene& scene, const std::vector<Polygon>& polygons, std::string scene_name)
      : scene_(scene), polygons_(polygons), scene_name_(std::move(scene_name)),
        light_group_(scene.lights.size()), polygon_group_(polygons.size()) {}

  // Puts the sources `member` names into group `g`; false when it names none.
  bool assign(size_t g, const std::string& group, const std::string& member) {
    bool found = false;
    for (size_t l = 0; l < scene_.lights.size(); ++l)
      if (scene_.lights[l].name == member || nodeName(scene_, scene_.lights[l]) == member)
        found = put(light_group_[l], g, group, "light '" + scene_.lights[l].name + "'");
    for (size_t p = 0; p < polygons_.size(); ++p)
      if (emits(scene_, polygons_[p]) && scene_.materials[polygons_[p].material].name == member)
        found = put(polygon_group_[p], g, group, "emissive material '" + member + "'");
    if (member == "sky" && scene_.sky) found = put(sky_group_, g, group, "the sky");
    return found;
  }

  // The extras' groups: a light's node's, an emissive polygon's region's.
  void assignFromExtras(std::vector<LightGroup>& groups) {
    const auto index = [&](const std::string& name) {
      for (size_t g = 0; g < groups.size(); ++g)
        if (groups[g].name == name) return g;
      groups.push_back(emptyGroup(name, {name}));
      names_[groups.size() - 1] = name;
      return groups.size() - 1;
    };
    for (size_t l = 0; l < scene_.lights.size(); ++l)
      if (!scene_.lights[l].group.empty()) light_group_[l] = index(scene_.lights[l].group);
    for (size_t p = 0; p < polygons_.size(); ++p) {
      const auto& group = scene_.regions.at(polygons_[p].region).group;
      if (group && emits(scene_, polygons_[p])) polygon_group_[p] = index(*group);
    }
  }

  // Fills each group's lists; what no group took goes to "default".
  void collect(std::vector<LightGroup>& groups) {
    std::optional<size_t> rest;
    const auto take = [&](std::optional<size_t>& slot) {
      if (slot) return *slot;
      if (!rest) {
        const auto named = std::find_if(groups.begin(), groups.end(), [](const LightGroup& g) { return g.name == kDefaultLightGroup; });
        rest = named != groups.end() ? size_t(named - groups.begin()) : groups.size();
        if (*rest == groups.size()) groups.push_back(emptyGroup(kDefaultLightGroup, {}));
      }
      return *rest;
    };
    for (size_t l = 0; l < scene_.lights.size(); ++l) groups[take(light_group_[l])].lights.push_back(uint32_t(l));
    for (size_t p = 0; p < polygons_.size(); ++p)
      if (emits(scene_, polygons_[p])) groups[take(polygon_group_[p])].polygons.push_back(uint32_t(p));
    if (scene_.sky) groups[take(sky_group_)].sky = true;
  }

 private:
  bool put(std::optional<size_t>& slot, size_t g, const std::string& group, const std::string& what) {
    if (slot && *slot != g)
      throw InputError(scene_name_ + ": light_groups." + group + ": " + what + " is in group '" + names_.at(*slot) +
                       "' already; a source belongs to one group");
    slot = g;
    names_[g] = group;
    return true;
  }

  const Scene& scene_;
  const std::vector<Polygon>& polygons_;
  std::string scene_name_;
  std::vector<std::optional<size_t>> light_group_, polygon_group_;
  std::optional<size_t> sky_group_;
  std::map<size_t, std::string> names_;
};

std::string folderFor(const std::string& name) {
  std::string f;
  for (const char c : name.substr(0, 64))
    f += isLightGroupName(std::string(1, c)) ? c : '_';
  if (f.empty() || f.front() == '.') f = "group" + f;
  return f;
}

void nameFolders(std::vector<LightGroup>& groups) {
  std::vector<std::string> taken;
  for (LightGroup& g : groups) {
    const std::string base = isLightGroupName(g.name) ? g.name : folderFor(g.name);
    g.folder = base;
    for (int k = 2; std::find(taken.begin(), taken.end(), g.folder) != taken.end(); ++k) g.folder = base + "_" + std::to_string(k);
    taken.push_back(g.folder);
  }
}

}  // namespace

std::string lightGroupNames(const std::vector<LightGroup>& groups) {
  std::string names;
  for (const LightGroup& g : groups) names += (names.empty() ? "" : ", ") + g.name;
  return names;
}

std::vector<LightGroup> resolveLightGroups(const Scene& scene, const std::vector<Polygon>& polygons,
                                           const LightGroupOptions& options, const std::string& scene_name) {
  std::vector<LightGroup> groups;
  Assignment assignment(scene, polygons, scene_name);
  if (options.from_extras) assignment.assignFromExtras(groups);
  for (const LightGroupSpec& spec : options.groups) {
    groups.push_back(emptyGroup(spec.name, spec.members));
    for (const std::string& member : spec.members)
      if (!assignment.assign(groups.size() - 1, spec.name, member))
        throw InputError(scene_name + ": light_groups." + spec.name + ": '" + member +
                         "' names no light, light node or emissive material of the scene" +
                         (member == "sky" ? " (and the bake has no sky)" : ""));
  }
  assignment.collect(groups);
  nameFolders(groups);
  for (const LightScene& light_scene : options.scenes)
    for (const auto& [name, weight] : light_scene.weights)
      if (std::none_of(groups.begin(), groups.end(), [&](const LightGroup& g) { return g.name == name; }))
        throw InputError(scene_name + ": light_scenes." + light_scene.name + ": no light group '" + name +
                         "' (the groups: " + lightGroupNames(groups) + ")");
  return groups;
}

GroupScene groupScene(const Scene& scene, const std::vector<Polygon>& polygons, const LightGroup& group) {
  GroupScene g{scene, polygons};
  std::vector<bool> lit_light(scene.lights.size(), false), lit_polygon(polygons.size(), false);
  for (const uint32_t l : group.lights) lit_light[l] = true;
  for (const uint32_t p : group.polygons) lit_polygon[p] = true;
  for (size_t l = 0; l < g.scene.lights.size(); ++l)
    if (!lit_light[l]) g.scene.lights[l].intensity = Rgb(0.0);
  if (!group.sky) g.scene.sky.reset();
  // A material none of the group's polygons uses goes dark in place (the triangles share it); one
  // that also lights polygons of other groups gets a dark copy for those.
  std::vector<bool> lit_material(scene.materials.size(), false);
  for (const uint32_t p : group.polygons) lit_material[polygons[p].material] = true;
  for (size_t m = 0; m < scene.materials.size(); ++m)
    if (!lit_material[m]) g.scene.materials[m].luminance = Rgb(0.0);
  std::map<uint32_t, uint32_t> dark;  // emissive material → its dark copy
  for (size_t p = 0; p < g.polygons.size(); ++p) {
    Polygon& polygon = g.polygons[p];
    if (lit_polygon[p] || !lit_material[polygon.material]) continue;
    auto [it, added] = dark.emplace(polygon.material, uint32_t(g.scene.materials.size()));
    if (added) {
      Material copy = scene.materials[polygon.material];
      copy.luminance = Rgb(0.0);
      g.scene.materials.push_back(std::move(copy));
    }
    polygon.material = it->second;
  }
  return g;
}

}  // namespace rad
