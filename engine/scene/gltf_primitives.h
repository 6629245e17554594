#pragma once
// Internal to the glTF import: mesh primitives to world-space triangles.
#include "engine/scene/gltf_accessors.h"
#include "engine/scene/gltf_context.h"
#include "engine/scene/gltf_materials.h"

#include <cstdint>
#include <string>
#include <vector>

namespace rad::gltf {

struct Vertices {
  std::vector<Vec3> position;
  std::vector<Vec3> normal;  // empty when absent
  std::vector<Vec2> uv0;     // empty when absent
};

class Primitives : public ImportContext {
 public:
  Primitives(const ImportContext& context, const Accessors& accessors, Materials& materials)
      : ImportContext(context), accessors_(accessors), materials_(materials) {}

  // Appends the primitive's triangles (world space, counter-clockwise from the front,
  // degenerate ones dropped) to scene.triangles and its record to scene.primitives.
  void importPrimitive(int node, int mesh, int primitive, const Mat4& world, uint32_t region);

 private:
  Vertices readVertices(const tinygltf::Primitive& prim, const std::string& element) const;
  void checkAttributeCounts(const tinygltf::Primitive& prim, const std::string& element) const;

  const Accessors& accessors_;
  Materials& materials_;
};

}  // namespace rad::gltf
