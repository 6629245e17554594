#pragma once
// Internal to the glTF import: perspective cameras at nodes.
#include "engine/scene/gltf_context.h"

#include <string>

namespace rad::gltf {

class Cameras : public ImportContext {
 public:
  explicit Cameras(const ImportContext& context) : ImportContext(context) {}

  // Appends camera `index` of the file, placed at the node, to scene.cameras.
  void importCamera(int index, const Mat4& world, const std::string& element);
};

}  // namespace rad::gltf
