// glTF 2.0 import with tinygltf. tinygltf parses the JSON and resolves buffers; everything
// the import reads from the parsed model is validated first (indices, bounds, finite
// numbers), because tinygltf 2.7 does not bounds-check accessors and a malformed file must
// end in an InputError, never in undefined behaviour.
//
// The parts, each in engine/scene/gltf_*: files (sandboxed loading), accessors, materials,
// primitives, nodes (tree and transforms), regions (node extras), lights (KHR_lights_punctual,
// EXT_lights_ies) and cameras. This file checks the file as a whole and runs them in order.
#include "engine/scene/gltf_import.h"

#include "engine/scene/gltf_accessors.h"
#include "engine/scene/gltf_cameras.h"
#include "engine/scene/gltf_context.h"
#include "engine/scene/gltf_files.h"
#include "engine/scene/gltf_lights.h"
#include "engine/scene/gltf_materials.h"
#include "engine/scene/gltf_nodes.h"
#include "engine/scene/gltf_primitives.h"
#include "engine/scene/gltf_regions.h"

#include <algorithm>
#include <iterator>
#include <string_view>
#include <utility>

namespace rad {
namespace {

class Importer : gltf::ImportContext {
 public:
  Importer(const tinygltf::Model& model, std::string file, Scene& scene)
      : ImportContext(model, std::move(file), scene),
        accessors_(*this),
        materials_(*this, accessors_),
        primitives_(*this, accessors_, materials_),
        regions_(*this),
        lights_(*this, accessors_),
        cameras_(*this),
        nodes_(*this, primitives_, regions_, lights_, cameras_) {}

  void run() {
    checkRequiredExtensions();
    accessors_.checkBufferViews();
    materials_.importMaterials();
    nodes_.importNodeTree();
    if (scene_.triangles.empty()) fail("scene", "no geometry (no triangles to light)");
  }

 private:
  void checkRequiredExtensions() const {
    static constexpr std::string_view kSupported[] = {
        "KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_mesh_quantization",
        "KHR_texture_transform", "KHR_materials_unlit", "EXT_lights_ies"};
    for (const auto& ext : model_.extensionsRequired)
      if (std::find(std::begin(kSupported), std::end(kSupported), ext) == std::end(kSupported))
        fail("extensionsRequired", "extension " + ext + " is not supported");
  }

  gltf::Accessors accessors_;
  gltf::Materials materials_;
  gltf::Primitives primitives_;
  gltf::Regions regions_;
  gltf::Lights lights_;
  gltf::Cameras cameras_;
  gltf::Nodes nodes_;
};

}  // namespace

Scene loadGltf(const std::filesystem::path& path) {
  Scene scene;
  scene.source = path;
  const std::string file = path.string();
  const tinygltf::Model model = gltf::parseModel(path, file, scene);
  Importer(model, file, scene).run();
  return scene;
}

}  // namespace rad
