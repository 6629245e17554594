#pragma once
// A SolverMesh over a scene built in code, with everything it borrows kept alive beside it: for
// the tests of the solver's parts (direct pass, links, oracle, queue, tallies, checkpoint),
// which each work on one SolverMesh without a whole solve.
#include "engine/scene/polygon.h"
#include "engine/solver/solver_mesh.h"
#include "engine/visibility/visibility.h"
#include "storage/memory_store.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

namespace rad::test {

struct MeshScene {
  Scene scene;
  std::vector<Polygon> polygons;
  std::unique_ptr<Visibility> vis;
  storage::MemoryStore own_store;
  std::unique_ptr<SolverMesh> mesh;

  // The front surface of the polygon of material `material` (each test quad has its own).
  uint32_t surfaceOf(uint32_t material) const {
    for (uint32_t s = 0; s < mesh->solution.surfaces.size(); ++s) {
      const Surface& surface = mesh->solution.surfaces[s];
      if (!surface.back && polygons[surface.polygon].material == material) return s;
    }
    ADD_FAILURE() << "no surface of material " << material;
    return 0;
  }
  const Frame& frameOf(uint32_t surface) const { return polygons[mesh->solution.surfaces[surface].polygon].frame; }
  SurfaceHierarchy& hierarchy(uint32_t surface) { return mesh->solution.hierarchies[surface]; }
};

// Merges `scene`, makes its visibility and a SolverMesh over `store` (the fixture's own
// MemoryStore when null). `edit` may change the merged polygons before anything borrows them.
template <class Edit>
std::unique_ptr<MeshScene> meshScene(Scene scene, const BakeOptions& options, storage::ElementStore* store,
                                     Edit&& edit) {
  auto m = std::make_unique<MeshScene>();
  m->scene = std::move(scene);
  MergeOptions merge;
  merge.merge = options.input_geometry == InputGeometry::polygons;
  m->polygons = mergeCoplanarTriangles(m->scene, merge);
  edit(m->polygons);
  m->vis = makeVisibility(options.visibility, m->scene, m->polygons, options.voxel_size);
  m->mesh = std::make_unique<SolverMesh>(m->scene, m->polygons, *m->vis, store ? *store : m->own_store, options);
  return m;
}

inline std::unique_ptr<MeshScene> meshScene(Scene scene, const BakeOptions& options = {},
                                            storage::ElementStore* store = nullptr) {
  return meshScene(std::move(scene), options, store, [](std::vector<Polygon>&) {});
}

// The solid angle of the triangle (a, b, c) seen from the origin (Van Oosterom and Strackee).
inline double triangleSolidAngle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
  const double numerator = std::abs(glm::dot(a, glm::cross(b, c)));
  const double denominator = la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la;
  double omega = 2.0 * std::atan2(numerator, denominator);
  if (omega < 0.0) omega += 2.0 * std::numbers::pi;
  return omega;
}

// The solid angle of the parallelogram p, p + u, p + u + v, p + v seen from `eye`.
inline double parallelogramSolidAngle(const Vec3& eye, const Vec3& p, const Vec3& u, const Vec3& v) {
  const Vec3 a = p - eye, b = p + u - eye, c = p + u + v - eye, d = p + v - eye;
  return triangleSolidAngle(a, b, c) + triangleSolidAngle(a, c, d);
}

}  // namespace rad::test
