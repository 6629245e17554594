// Solver::create: the solver options.solver names, and the options each refuses.
#include "engine/solver/solver.h"

#include "engine/solver/gathering_solver.h"
#include "engine/solver/shooting_solver.h"
#include "storage/memory_store.h"
#include "tests/engine/scene_fixtures.h"

#include <gtest/gtest.h>

#include <numbers>

namespace rad {
namespace {

// An emitter of exitance 1 over a black unit square 1 m below it.
struct Pair {
  Scene scene;
  std::vector<Polygon> polygons;
  std::unique_ptr<Visibility> vis;
  storage::MemoryStore store;

  Pair() {
    test::addQuad(scene, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, test::addMaterial(scene, 0.0, 1.0 / std::numbers::pi));
    test::addQuad(scene, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, test::addMaterial(scene, 0.0));
    polygons = mergeCoplanarTriangles(scene);
    vis = makeVisibility(VisibilityKind::embree, scene, polygons);
  }
  std::unique_ptr<Solver> create(const BakeOptions& options) {
    return Solver::create(scene, polygons, *vis, store, options);
  }
};

TEST(Solver, CreatesTheShootingSolverByDefault) {
  Pair p;
  const auto solver = p.create(BakeOptions{});
  ASSERT_NE(solver, nullptr);
  EXPECT_NE(dynamic_cast<ShootingSolver*>(solver.get()), nullptr);
  EXPECT_EQ(dynamic_cast<GatheringSolver*>(solver.get()), nullptr);
  EXPECT_EQ(solver->solution().surfaces.size(), 2u);
  // It shoots: the emitter's shot and no Gauss–Seidel sweep.
  const SolveStats stats = solver->solve();
  EXPECT_GT(stats.shots, 0u);
  EXPECT_EQ(stats.iterations, 0);
}

TEST(Solver, CreatesTheGatheringSolverWhenAsked) {
  Pair p;
  BakeOptions options;
  options.solver = SolverKind::gathering;
  const auto solver = p.create(options);
  ASSERT_NE(solver, nullptr);
  EXPECT_NE(dynamic_cast<GatheringSolver*>(solver.get()), nullptr);
  EXPECT_EQ(dynamic_cast<ShootingSolver*>(solver.get()), nullptr);
  // It sweeps over kept links and shoots nothing.
  const SolveStats stats = solver->solve();
  EXPECT_GT(stats.iterations, 0);
  EXPECT_GT(stats.stored_links, 0u);
  EXPECT_EQ(stats.shots, 0u);
}

TEST(Solver, TheGatheringSolverRefusesANonHaarBasis) {
  for (const BasisKind basis : {BasisKind::linear, BasisKind::quadratic}) {
    Pair p;
    BakeOptions options;
    options.solver = SolverKind::gathering;
    options.basis = basis;
    EXPECT_THROW(p.create(options), InputError) << basisName(basis);
    // The shooting solver takes it.
    options.solver = SolverKind::shooting;
    EXPECT_NO_THROW(p.create(options)) << basisName(basis);
  }
}

TEST(Solver, LinksAllRefusesANonHaarBasis) {
  Pair p;
  BakeOptions options;
  options.links = LinkPolicy::all;
  EXPECT_NO_THROW(p.create(options));
  options.basis = BasisKind::linear;
  EXPECT_THROW(p.create(options), InputError);
}

}  // namespace
}  // namespace rad
