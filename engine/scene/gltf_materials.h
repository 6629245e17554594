#pragma once
// Internal to the glTF import: materials (base colour and emission, textures by their mean).
#include "engine/scene/gltf_accessors.h"
#include "engine/scene/gltf_context.h"

#include <cstdint>
#include <optional>
#include <string>

namespace rad::gltf {

class Materials : public ImportContext {
 public:
  Materials(const ImportContext& context, const Accessors& accessors)
      : ImportContext(context), accessors_(accessors) {}

  // Appends every material of the file to scene.materials, in file order.
  void importMaterials();
  // The scene material of a primitive's `material` (-1: glTF's default, added on first use).
  uint32_t materialIndex(int gltfMaterial, const std::string& element);

 private:
  Material importMaterial(size_t index);
  double emissiveStrength(const tinygltf::Material& m, const std::string& element) const;
  Rgb clampReflectance(const Rgb& r, const std::string& element);
  std::optional<Rgb> meanTexture(int texture, const std::string& element);

  const Accessors& accessors_;
  std::optional<uint32_t> default_material_;
};

}  // namespace rad::gltf
