// The channel solves reuse the luminance solve's mesh: a solver with refine_mesh = false that
// loads the hierarchies from the store must keep the mesh exactly and still reach the physics.
#include "engine/scene/polygon.h"
#include "engine/mesh/surfaces_at.h"
#include "engine/solver/shooting_solver.h"
#include "engine/visibility/embree_scene.h"
#include "storage/memory_store.h"
#include "tests/engine/scene_fixtures.h"

#include <gtest/gtest.h>

#include <numbers>

namespace rad {
namespace {

class FrozenMesh : public ::testing::TestWithParam<BasisKind> {};

TEST_P(FrozenMesh, ReloadedHierarchiesKeepTheirMeshAndReachTheFurnace) {
  const double rho = 0.5, le = 100.0;
  Scene scene;
  test::addClosedBox(scene, {0, 0, 0}, {1, 1, 1}, test::addMaterial(scene, rho, le));
  const std::vector<Polygon> polygons = mergeCoplanarTriangles(scene);
  const EmbreeScene vis(scene, polygons);
  storage::MemoryStore store;
  BakeOptions options;
  options.residual = 1e-4;
  options.basis = GetParam();
  ShootingSolver refining(scene, polygons, vis, store, options);
  refining.solve();
  const size_t elements = elementCount(refining.solution());

  // Twice the emission on the frozen mesh with a tenth of the oracle tolerance (a refining
  // solver would split further): twice the answer, and not one element more.
  Scene brighter = scene;
  brighter.materials[0].luminance *= 2.0;
  BakeOptions frozen = options;
  frozen.refine_mesh = false;
  frozen.passes = 1;
  frozen.oracle_tolerance = options.oracle_tolerance / 10.0;
  ShootingSolver solver(brighter, polygons, vis, store, frozen);
  solver.loadHierarchies();
  ASSERT_EQ(elementCount(solver.solution()), elements);
  const SolveStats stats = solver.solve();
  EXPECT_TRUE(stats.converged);
  EXPECT_EQ(elementCount(solver.solution()), elements);
  const double expected = 2.0 * std::numbers::pi * le / (1.0 - rho);
  for (const auto& h : solver.solution().hierarchies)
    for (const Element& e : h.elements)
      if (e.isLeaf()) {
        ASSERT_NEAR(luminance(e.irradiance) / expected, 1.0, 0.01);
      }
}

INSTANTIATE_TEST_SUITE_P(Bases, FrozenMesh, ::testing::Values(BasisKind::haar, BasisKind::linear, BasisKind::quadratic),
                         [](const auto& info) { return basisName(info.param); });

}  // namespace
}  // namespace rad
