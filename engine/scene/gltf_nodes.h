#pragma once
// Internal to the glTF import: the node tree, its transforms, and what each node carries.
#include "engine/scene/gltf_cameras.h"
#include "engine/scene/gltf_context.h"
#include "engine/scene/gltf_grids.h"
#include "engine/scene/gltf_lights.h"
#include "engine/scene/gltf_primitives.h"
#include "engine/scene/gltf_regions.h"

#include <cstdint>
#include <string>
#include <vector>

namespace rad::gltf {

class Nodes : public ImportContext {
 public:
  Nodes(const ImportContext& context, Primitives& primitives, Regions& regions, Lights& lights, Cameras& cameras)
      : ImportContext(context), primitives_(primitives), regions_(regions), lights_(lights), cameras_(cameras),
        grids_(context) {}

  // Imports the default scene's node tree (every root node when the file has no scenes):
  // scene.nodes, and each node's meshes, camera and lights.
  void importNodeTree();

 private:
  std::vector<int> rootNodes();
  Mat4 localTransform(const tinygltf::Node& n, const std::string& element) const;
  void importNodeContent(int index, const tinygltf::Node& node, const Mat4& world, const std::string& element,
                         uint32_t region);

  Primitives& primitives_;
  Regions& regions_;
  Lights& lights_;
  Cameras& cameras_;
  Grids grids_;
};

}  // namespace rad::gltf
