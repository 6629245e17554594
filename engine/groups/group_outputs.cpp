#include "engine/groups/group_outputs.h"

#include "engine/lighting/lighting_report.h"
#include "engine/mesh/hierarchy.h"
#include "storage/memory_store.h"
#include "storage/snapshot.h"

namespace rad {

using nlohmann::json;

std::string groupStoreUri(const std::string& folder) { return "groups/" + folder + "/store.bin"; }

void writeGroupStores(const std::filesystem::path& out_dir, const std::vector<GroupAnswer>& groups) {
  for (const GroupAnswer& g : groups) {
    storage::MemoryStore store;
    for (uint32_t s = 0; s < g.solution.hierarchies.size(); ++s)
      putHierarchy(store, {storage::RecordKind::hierarchy, s}, g.solution.hierarchies[s]);
    const std::filesystem::path file = out_dir / groupStoreUri(g.group.folder);
    std::filesystem::create_directories(file.parent_path());
    storage::saveSnapshot(store, file);
  }
}

json lightGroupsJson(const std::vector<GroupAnswer>& groups, const std::vector<LightmapGroupPages>& pages,
                     const std::vector<json>& lighting) {
  json out = json::array();
  for (size_t i = 0; i < groups.size(); ++i) {
    const GroupAnswer& g = groups[i];
    json uris = json::array();
    for (const LightmapGroupPages& p : pages)
      if (p.name == g.group.name)
        for (const LightmapPageFiles& f : p.pages) uris.push_back(f.hdr);
    const double unshot = g.stats.convergence.empty() ? 1.0 : g.stats.convergence.back().unshot_fraction;
    json entry = {{"name", g.group.name},
                  {"members", g.group.members},
                  {"lights", g.group.lights.size()},
                  {"emissive_polygons", g.group.polygons.size()},
                  {"sky", g.group.sky},
                  {"injected_flux_lm", g.stats.injected_flux_lm},
                  {"shots", g.stats.shots},
                  {"converged", g.stats.converged},
                  {"unshot_fraction", unshot},
                  {"solve_s", g.solve_s},
                  {"store", groupStoreUri(g.group.folder)},
                  {"lightmaps", uris}};
    if (i < lighting.size()) entry["lighting"] = lighting[i];
    out.push_back(std::move(entry));
  }
  return out;
}

json groupLinksJson(const GroupLinksRecord& r) {
  return {{"how", "one frozen all-on solve kept its refined interactions (links: all); the groups' shots deposit through them"},
          {"shots", r.stats.shots},
          {"stored_links", r.stats.stored_links},
          {"stored_link_bytes", r.stats.stored_link_bytes},
          {"solve_s", r.solve_s}};
}

json lightScenesJson(const std::vector<LightScene>& scenes, const json& groups_json) {
  json out = json::array();
  for (const LightScene& scene : scenes) {
    std::vector<std::pair<const json*, double>> weighted;
    json weights = json::object();
    for (const auto& [name, w] : scene.weights) {
      weights[name] = w;
      for (const json& g : groups_json)
        if (g.at("name") == name && g.contains("lighting")) weighted.emplace_back(&g.at("lighting"), w);
    }
    json entry = lightSceneLighting(weighted);
    entry["name"] = scene.name;
    entry["weights"] = weights;
    out.push_back(std::move(entry));
  }
  return out;
}

}  // namespace rad
