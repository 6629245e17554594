#pragma once
// A scene built in code, merged, ray-traced and solved, for the physics tests: everything the
// solver borrows kept alive together, and the illuminance query at a point.
#include "engine/scene/polygon.h"
#include "engine/query/point_irradiance.h"
#include "engine/solver/solver.h"
#include "storage/memory_store.h"

#include <memory>
#include <vector>

namespace rad::test {

struct SolvedScene {
  Scene scene;
  std::vector<Polygon> polygons;
  std::unique_ptr<Visibility> vis;
  storage::MemoryStore store;
  std::unique_ptr<Solver> solver;
  SolveStats stats;

  double luxAt(const Vec3& x, const Vec3& n) const {
    return luminance(irradianceAtPoint(scene, polygons, solver->solution(), *vis, x, n));
  }
};

// Solves `scene` with the solver `options` names; `S` is SolvedScene or a test's own extension of it.
template <class S = SolvedScene>
std::unique_ptr<S> solveScene(Scene scene, const BakeOptions& options = {}) {
  auto s = std::make_unique<S>();
  s->scene = std::move(scene);
  MergeOptions merge;
  merge.merge = options.input_geometry == InputGeometry::polygons;
  s->polygons = mergeCoplanarTriangles(s->scene, merge);
  s->vis = makeVisibility(options.visibility, s->scene, s->polygons, options.voxel_size);
  s->solver = Solver::create(s->scene, s->polygons, *s->vis, s->store, options);
  s->stats = s->solver->solve();
  return s;
}

}  // namespace rad::test
