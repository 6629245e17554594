// glTF mesh primitives: triangles, strips and fans assembled from validated accessors and
// transformed to world space.
#include "engine/scene/gltf_primitives.h"

#include <algorithm>
#include <array>
#include <utility>

namespace rad::gltf {
namespace {

// Mirror a triangle so that its world winding stays counter-clockwise from the front.
void swapWinding(Triangle& t) {
  std::swap(t.p[1], t.p[2]);
  std::swap(t.p_local[1], t.p_local[2]);
  std::swap(t.n_local[1], t.n_local[2]);
  std::swap(t.uv0[1], t.uv0[2]);
}

// Zero area relative to the triangle's size: collinear vertices give a rounding-level cross.
bool isDegenerate(const Triangle& t) {
  const Vec3 e0 = t.p[1] - t.p[0], e1 = t.p[2] - t.p[0], e2 = t.p[2] - t.p[1];
  const double longest2 = std::max({glm::dot(e0, e0), glm::dot(e1, e1), glm::dot(e2, e2)});
  const double cross = glm::length(glm::cross(e0, e1));
  return !(cross > 1e-12 * longest2);
}

// Triangles of a primitive as vertex-index triples, per glTF 3.7.2.1 (strip and fan orders).
std::vector<std::array<uint32_t, 3>> assembleTriangles(int mode, const std::vector<uint32_t>& idx) {
  std::vector<std::array<uint32_t, 3>> tris;
  const size_t n = idx.size();
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    for (size_t i = 0; i + 2 < n; i += 3) tris.push_back({idx[i], idx[i + 1], idx[i + 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < n; ++i)
      tris.push_back({idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t i = 0; i + 2 < n; ++i) tris.push_back({idx[i + 1], idx[i + 2], idx[0]});
  }
  return tris;
}

}  // namespace

Vertices Primitives::readVertices(const tinygltf::Primitive& prim, const std::string& element) const {
  Vertices v;
  v.position = accessors_.readVectors<3>(prim.attributes.at("POSITION"), element + ".POSITION");
  if (const auto n = prim.attributes.find("NORMAL"); n != prim.attributes.end()) {
    v.normal = accessors_.readVectors<3>(n->second, element + ".NORMAL");
    if (v.normal.size() != v.position.size()) fail(element, "NORMAL and POSITION counts differ");
  }
  if (const auto t = prim.attributes.find("TEXCOORD_0"); t != prim.attributes.end()) {
    v.uv0 = accessors_.readVectors<2>(t->second, element + ".TEXCOORD_0");
    if (v.uv0.size() != v.position.size()) fail(element, "TEXCOORD_0 and POSITION counts differ");
  }
  return v;
}

// All attributes of a primitive describe the same vertices (glTF 3.7.2.1).
void Primitives::checkAttributeCounts(const tinygltf::Primitive& prim, const std::string& element) const {
  const size_t count = accessors_.accessor(prim.attributes.at("POSITION"), element + ".POSITION").count;
  for (const auto& [name, index] : prim.attributes)
    if (accessors_.accessor(index, element + "." + name).count != count)
      fail(element, "attribute " + name + " has a different count than POSITION");
}

void Primitives::importPrimitive(int node, int mesh, int primitive, const Mat4& world, uint32_t region) {
  const tinygltf::Primitive& prim = model_.meshes[static_cast<size_t>(mesh)].primitives[static_cast<size_t>(primitive)];
  const std::string element = indexed("meshes", static_cast<size_t>(mesh)) + "." +
                              indexed("primitives", static_cast<size_t>(primitive));
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  if (mode <= TINYGLTF_MODE_LINE_STRIP) {
    warn(element, "points and lines carry no area; skipped");
    return;
  }
  if (mode > TINYGLTF_MODE_TRIANGLE_FAN) fail(element, "mode " + std::to_string(mode) + " is not valid");
  if (prim.attributes.count("POSITION") == 0) {
    warn(element, "no POSITION; skipped");
    return;
  }
  checkAttributeCounts(prim, element);
  const Vertices v = readVertices(prim, element);
  std::vector<uint32_t> indices;
  if (prim.indices >= 0) {
    indices = accessors_.readIndices(prim.indices, v.position.size(), element + ".indices");
  } else {
    indices.resize(v.position.size());
    for (size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<uint32_t>(i);
  }
  if (mode == TINYGLTF_MODE_TRIANGLES && indices.size() % 3 != 0)
    warn(element, "vertex count is not a multiple of 3; the rest is ignored");

  SourcePrimitive source;
  source.node = node;
  source.mesh = mesh;
  source.primitive = primitive;
  source.material = prim.material;
  source.material_id = materials_.materialIndex(prim.material, element);
  source.world = world;
  source.has_normals = !v.normal.empty();
  source.has_texcoord0 = !v.uv0.empty();
  source.first_triangle = static_cast<uint32_t>(scene_.triangles.size());
  const auto sourceIndex = static_cast<uint32_t>(scene_.primitives.size());
  // A mirroring transform turns counter-clockwise into clockwise (glTF 3.7.4).
  const bool mirrored = glm::determinant(glm::dmat3(world)) < 0.0;

  for (const auto& tri : assembleTriangles(mode, indices)) {
    ++scene_.input_triangles;
    Triangle t;
    for (int k = 0; k < 3; ++k) {
      const uint32_t i = tri[static_cast<size_t>(k)];
      t.p_local[k] = v.position[i];
      t.p[k] = Vec3(world * glm::dvec4(v.position[i], 1.0));
      if (!isFinite(t.p[k])) fail(element, "a transformed position is not finite");
      if (!v.normal.empty()) t.n_local[k] = v.normal[i];
      if (!v.uv0.empty()) t.uv0[k] = v.uv0[i];
    }
    if (mirrored) swapWinding(t);
    if (isDegenerate(t)) continue;
    t.material = source.material_id;
    t.source = sourceIndex;
    t.region = region;
    scene_.triangles.push_back(t);
  }
  source.triangle_count = static_cast<uint32_t>(scene_.triangles.size()) - source.first_triangle;
  scene_.primitives.push_back(source);
}

}  // namespace rad::gltf
