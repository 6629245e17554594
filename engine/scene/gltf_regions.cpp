// Region parameters read from node extras: a node's extras.radiosity starts a region that its
// subtree inherits.
#include "engine/scene/gltf_regions.h"

#include "engine/components.h"

#include <cmath>
#include <utility>

namespace rad::gltf {

uint32_t Regions::nodeRegion(const tinygltf::Node& node, const std::string& element, uint32_t parent_region) {
  if (!node.extras.IsObject() || !node.extras.Has("radiosity")) return parent_region;
  const std::string where = element + (node.name.empty() ? "" : " '" + node.name + "'") + ".extras.radiosity";
  const tinygltf::Value& params = node.extras.Get("radiosity");
  if (!params.IsObject()) fail(where, "must be an object {\"tolerance\": T, \"basis\": NAME, \"bake\": BOOL, \"texel_density\": D, \"room\": NAME, \"group\": NAME}");
  Region region = scene_.regions[parent_region];
  region.node = node.name.empty() ? element : node.name;
  for (const std::string& key : params.Keys()) readRegionKey(region, key, params.Get(key), where + "." + key);
  scene_.regions.push_back(std::move(region));
  return static_cast<uint32_t>(scene_.regions.size() - 1);
}

void Regions::readRegionKey(Region& region, const std::string& key, const tinygltf::Value& v,
                            const std::string& where) const {
  if (key == "tolerance") {
    if (!v.IsNumber()) fail(where, "expected a number");
    const double tolerance = v.GetNumberAsDouble();
    if (!std::isfinite(tolerance) || tolerance <= 0.0) fail(where, "must be a positive finite number");
    region.tolerance = tolerance;
  } else if (key == "basis") {
    if (!v.IsString()) fail(where, "expected a string (available: " + joinedNames(componentNames("basis")) + ")");
    try {
      region.basis = basisNamed(v.Get<std::string>());
    } catch (const OptionValueError& e) {
      fail(where, e.what());
    }
  } else if (key == "bake") {
    if (!v.IsBool()) fail(where, "expected true or false");
    region.bake = v.Get<bool>();
  } else if (key == "texel_density") {
    if (!v.IsNumber()) fail(where, "expected a number (lightmap texels per metre)");
    const double density = v.GetNumberAsDouble();
    if (!std::isfinite(density) || density <= 0.0) fail(where, "must be a positive finite number (texels per metre)");
    region.texel_density = density;
  } else if (key == "room" || key == "group") {
    if (!v.IsString() || v.Get<std::string>().empty()) fail(where, "expected a non-empty string (a name)");
    (key == "room" ? region.room : region.group) = v.Get<std::string>();
  } else if (key == "grid") {
    // A calculation grid, not a region parameter: gltf_grids.cpp reads it.
  } else {
    fail(where, "unknown key (valid: tolerance, basis, bake, texel_density, room, group, grid)");
  }
}

}  // namespace rad::gltf
