#pragma once
// Internal to the glTF import: region parameters from node extras
// {"radiosity": {"tolerance": T, "basis": NAME, "bake": B, "texel_density": D}}.
#include "engine/scene/gltf_context.h"

#include <cstdint>
#include <string>

namespace rad::gltf {

class Regions : public ImportContext {
 public:
  explicit Regions(const ImportContext& context) : ImportContext(context) {}

  // The region of a node: its parent's, or a new one when its extras set parameters (the
  // parent's with these overriding).
  uint32_t nodeRegion(const tinygltf::Node& node, const std::string& element, uint32_t parent_region);

 private:
  void readRegionKey(Region& region, const std::string& key, const tinygltf::Value& v,
                     const std::string& where) const;
};

}  // namespace rad::gltf
