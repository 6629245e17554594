#pragma once
// The job spec's "light_groups" (engine/scene/light_groups.h resolves them against a scene):
//   "light_groups": {"NAME": ["MEMBER", ...], ...}   or   "light_groups": "extras"
// A member is a light's name or its node's, an emissive material's name, or "sky"; "extras"
// takes the groups the nodes' extras.radiosity.group name. Unset, no group is solved.
//   "light_scenes": {"NAME": {"GROUP": WEIGHT, ...}, ...}
// A light scene is a weighted mix of groups whose grid statistics the report gives.
#include <algorithm>
#include <string>
#include <utility>
#include <vector>

namespace rad {

// A spec's group name is a file name under the bake folder (lightmaps/<name>/): letters, digits,
// '_', '-', '.', 1 to 64 of them, not starting with '.'.
inline bool isLightGroupName(const std::string& name) {
  if (name.empty() || name.size() > 64 || name.front() == '.') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
  });
}

struct LightGroupSpec {
  std::string name;
  std::vector<std::string> members;
};

struct LightScene {
  std::string name;
  std::vector<std::pair<std::string, double>> weights;  // group → weight (≥ 0), by group name
};

struct LightGroupOptions {
  bool from_extras = false;
  std::vector<LightGroupSpec> groups;  // by name
  std::vector<LightScene> scenes;      // by name
  bool enabled() const { return from_extras || !groups.empty(); }
};

}  // namespace rad
