#pragma once
// Light groups (circuits, light scenes): which of a scene's sources (punctual and photometric
// lights, emissive surfaces, the sky) belong to which named group, and the scene with only one
// group's sources lit. Radiosity is linear in the emission, so each group's answer solved on one
// frozen mesh adds up to the all-on bake, and any weighted mix is the same weighted sum.
#include "engine/scene/light_group_options.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"

#include <cstdint>
#include <string>
#include <vector>

namespace rad {

// Sources left out of every named group go to this one.
inline constexpr const char* kDefaultLightGroup = "default";

// A group resolved against a scene: the indices of its sources.
// An extras group named like no file (isLightGroupName: "circuit A") gets a folder of such
// characters ("circuit_A"), numbered where two meet.
struct LightGroup {
  std::string name;
  std::string folder;                // its files' folder name: the name, or made one (isLightGroupName)
  std::vector<std::string> members;  // as given (from_extras: the group's name)
  std::vector<uint32_t> lights;      // into Scene::lights
  std::vector<uint32_t> polygons;    // the emissive polygons, into the merged polygons
  bool sky = false;
  bool empty() const { return lights.empty() && polygons.empty() && !sky; }
};

// Every source in exactly one group; the rest in "default" (only when it has any). Throws
// InputError naming the scene and the group where a member names nothing or a source is in two,
// or the light scene whose weight names no group.
std::vector<LightGroup> resolveLightGroups(const Scene& scene, const std::vector<Polygon>& polygons,
                                           const LightGroupOptions& options, const std::string& scene_name);

// "A, B, default": the groups' names, for messages.
std::string lightGroupNames(const std::vector<LightGroup>& groups);

// The scene with only `group`'s sources: other lights at zero intensity, other emissive polygons
// on a dark copy of their material (same reflectance), no sky unless the group has it. The
// polygons keep their order and shape, so the frozen mesh fits them.
struct GroupScene {
  Scene scene;
  std::vector<Polygon> polygons;
};
GroupScene groupScene(const Scene& scene, const std::vector<Polygon>& polygons, const LightGroup& group);


}  // namespace rad
