// SolverCheckpoint: what save() commits, load() on a fresh mesh over the same store gives back
// (the loop's counters, the statistics, the convergence series, the hierarchies, the links
// found); a record of another scene is refused.
#include "engine/solver/solver_checkpoint.h"

#include "engine/mesh/hierarchy.h"
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solver/solver_mesh_fixture.h"

#include <gtest/gtest.h>

#include <regex>
#include <stdexcept>
#include <string>

namespace rad {
namespace {

Scene facingSquares() {
  Scene scene;
  test::addQuad(scene, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, test::addMaterial(scene, 0.5, 1.0));
  test::addQuad(scene, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, test::addMaterial(scene, 0.5));
  return scene;
}

SolveStats someStats() {
  SolveStats s;
  s.shots = 17;
  s.passes = 2;
  s.injected_flux_lm = 123.25;
  s.direct_s = 0.75;
  s.direct_light_pairs = 9;
  s.shooting_s = 4.5;
  s.converged = true;
  s.stopped_by_time = true;
  s.max_form_factor_sum = 0.96875;
  s.max_raw_form_factor_sum = 1.03125;
  s.max_closure_deficit = 0.0078125;
  s.closed_shots = 5;
  s.enclosed_shots = 7;
  s.enclosed_shot_lm = 96.5;
  s.enclosed_lost_lm = 0.375;
  s.max_form_factor_surface = 1;
  s.max_power_created_lm = -0.5;
  s.top_level_links = 2;
  s.refined_interactions = 4321;
  s.convergence = {{0.5, 0.25, 0.125, 10, 1000, 1}, {1.5, 0.0625, 0.03125, 20, 2000, 1}, {2.5, 0.01, 0.005, 40, 3000, 2}};
  return s;
}

LoopState someLoop() { return {2, 1234, 56.5, 789}; }

void expectSameStats(const SolveStats& a, const SolveStats& b) {
  EXPECT_EQ(a.shots, b.shots);
  EXPECT_EQ(a.passes, b.passes);
  EXPECT_EQ(a.injected_flux_lm, b.injected_flux_lm);
  EXPECT_EQ(a.direct_s, b.direct_s);
  EXPECT_EQ(a.direct_light_pairs, b.direct_light_pairs);
  EXPECT_EQ(a.shooting_s, b.shooting_s);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(a.stopped_by_time, b.stopped_by_time);
  EXPECT_EQ(a.max_form_factor_sum, b.max_form_factor_sum);
  EXPECT_EQ(a.max_raw_form_factor_sum, b.max_raw_form_factor_sum);
  EXPECT_EQ(a.max_closure_deficit, b.max_closure_deficit);
  EXPECT_EQ(a.closed_shots, b.closed_shots);
  EXPECT_EQ(a.enclosed_shots, b.enclosed_shots);
  EXPECT_EQ(a.enclosed_shot_lm, b.enclosed_shot_lm);
  EXPECT_EQ(a.enclosed_lost_lm, b.enclosed_lost_lm);
  EXPECT_EQ(a.max_form_factor_surface, b.max_form_factor_surface);
  EXPECT_EQ(a.max_power_created_lm, b.max_power_created_lm);
  EXPECT_EQ(a.top_level_links, b.top_level_links);
  EXPECT_EQ(a.refined_interactions, b.refined_interactions);
  ASSERT_EQ(a.convergence.size(), b.convergence.size());
  for (size_t i = 0; i < a.convergence.size(); ++i) {
    EXPECT_EQ(a.convergence[i].t_s, b.convergence[i].t_s) << i;
    EXPECT_EQ(a.convergence[i].residual, b.convergence[i].residual) << i;
    EXPECT_EQ(a.convergence[i].unshot_fraction, b.convergence[i].unshot_fraction) << i;
    EXPECT_EQ(a.convergence[i].elements, b.convergence[i].elements) << i;
    EXPECT_EQ(a.convergence[i].rss_bytes, b.convergence[i].rss_bytes) << i;
    EXPECT_EQ(a.convergence[i].pass, b.convergence[i].pass) << i;
  }
}

TEST(SolverCheckpoint, SaveThenLoadOnAFreshMeshRestoresTheState) {
  storage::MemoryStore store;
  EXPECT_FALSE(hasSolverCheckpoint(store));
  {
    auto m = test::meshScene(facingSquares(), BakeOptions{}, &store);
    SolverMesh& mesh = *m->mesh;
    SolverCheckpoint checkpoint(mesh);
    EXPECT_FALSE(checkpoint.exists());
    // A refined surface 1 with light on it, the links of surface 0 found, a frozen mesh.
    splitElement(m->hierarchy(1), 0, m->frameOf(1), mesh.root_pieces[mesh.solution.surfaces[1].polygon],
                 mesh.options.strip_aspect);
    m->hierarchy(1).elements[3].irradiance = Rgb(7.0);
    LinkSet links(mesh);
    links.of(0);
    mesh.mesh_frozen = true;
    mesh.mesh_frozen_at_elements = 6;
    mesh.direct_coarsening = 4.0;
    checkpoint.save(someLoop(), someStats(), 12.5, true);
    EXPECT_TRUE(checkpoint.exists());
    EXPECT_TRUE(hasSolverCheckpoint(store));
  }
  auto m = test::meshScene(facingSquares(), BakeOptions{}, &store);
  SolverMesh& mesh = *m->mesh;
  ASSERT_EQ(m->hierarchy(1).elements.size(), 1u);  // a fresh root until loaded
  SolverCheckpoint checkpoint(mesh);
  EXPECT_TRUE(checkpoint.exists());
  LinkSet links(mesh);
  LoopState loop;
  SolveStats stats;
  const auto resumed = checkpoint.load(loop, links, stats);
  ASSERT_TRUE(resumed.has_value());
  EXPECT_EQ(resumed->elapsed_s, 12.5);
  EXPECT_TRUE(resumed->finished);
  const LoopState want = someLoop();
  EXPECT_EQ(loop.pass, want.pass);
  EXPECT_EQ(loop.mesh_before, want.mesh_before);
  EXPECT_EQ(loop.injected, want.injected);
  EXPECT_EQ(loop.refined_interactions, want.refined_interactions);
  expectSameStats(stats, someStats());
  // The mesh as it was saved.
  ASSERT_EQ(m->hierarchy(1).elements.size(), 5u);
  EXPECT_TRUE(m->hierarchy(1).elements[3].irradiance == Rgb(7.0));
  EXPECT_TRUE(mesh.mesh_frozen);
  EXPECT_EQ(mesh.mesh_frozen_at_elements, 6u);
  EXPECT_EQ(mesh.direct_coarsening, 4.0);
  // As the store has it: nothing to put again.
  for (char d : mesh.dirty) EXPECT_EQ(d, 0);
  // The links found before it count as found.
  EXPECT_TRUE(links.known(0));
  EXPECT_EQ(links.knownLinks(0), std::vector<uint32_t>{1});
}

TEST(SolverCheckpoint, LoadWithoutARecordGivesNothing) {
  auto m = test::meshScene(facingSquares());
  SolverCheckpoint checkpoint(*m->mesh);
  LinkSet links(*m->mesh);
  LoopState loop;
  SolveStats stats;
  EXPECT_FALSE(checkpoint.load(loop, links, stats).has_value());
  EXPECT_EQ(loop.pass, 0);
  EXPECT_EQ(stats.shots, 0u);
}

TEST(SolverCheckpoint, ARecordOfAnotherSceneIsRefused) {
  storage::MemoryStore store;
  {
    auto m = test::meshScene(facingSquares(), BakeOptions{}, &store);  // 2 surfaces
    SolverCheckpoint(*m->mesh).save(someLoop(), someStats(), 1.0, false);
  }
  Scene box;
  test::addClosedBox(box, {0, 0, 0}, {1, 1, 1}, test::addMaterial(box, 0.5));
  auto m = test::meshScene(std::move(box), BakeOptions{}, &store);  // 6 surfaces
  ASSERT_EQ(m->mesh->solution.surfaces.size(), 6u);
  SolverCheckpoint checkpoint(*m->mesh);
  LinkSet links(*m->mesh);
  LoopState loop;
  SolveStats stats;
  try {
    checkpoint.load(loop, links, stats);
    FAIL() << "loaded another scene's checkpoint";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    // Both counts, as numbers of their own.
    EXPECT_TRUE(std::regex_search(what, std::regex("\\b2\\b"))) << what;
    EXPECT_TRUE(std::regex_search(what, std::regex("\\b6\\b"))) << what;
  }
  // Nothing was taken from it.
  EXPECT_EQ(loop.pass, 0);
  EXPECT_EQ(stats.shots, 0u);
}

TEST(SolverCheckpoint, WithCheckpointsOffOnlyTheHierarchiesAreStored) {
  storage::MemoryStore store;
  BakeOptions options;
  options.checkpoint_interval_s = 0.0;
  auto m = test::meshScene(facingSquares(), options, &store);
  SolverCheckpoint(*m->mesh).save(someLoop(), someStats(), 1.0, false);
  EXPECT_FALSE(hasSolverCheckpoint(store));
  EXPECT_TRUE(store.contains({storage::RecordKind::hierarchy, 0}));
  EXPECT_TRUE(store.contains({storage::RecordKind::hierarchy, 1}));
}

}  // namespace
}  // namespace rad
