// ShooterQueue: Southwell's choice, the surface with the most unshot flux (exitance × area),
// equal ones (within 1e-9 relative) in index order, none when nothing is left to shoot.
#include "engine/solver/shooter_queue.h"

#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solver/solver_mesh_fixture.h"

#include <gtest/gtest.h>

namespace rad {
namespace {

// Four unit squares side by side, each of its own material; `exitance` per surface (lm/m²),
// so each holds that many lumens unshot.
struct Queue {
  std::unique_ptr<test::MeshScene> m;
  std::unique_ptr<LinkSet> links;
  std::unique_ptr<ShooterQueue> queue;

  explicit Queue(size_t n) {
    Scene scene;
    for (size_t i = 0; i < n; ++i) {
      const double x = 2.0 * static_cast<double>(i);
      test::addQuad(scene, {x, 0, 0}, {x, 0, 1}, {x + 1, 0, 1}, {x + 1, 0, 0}, test::addMaterial(scene, 0.5));
    }
    m = test::meshScene(std::move(scene));
    links = std::make_unique<LinkSet>(*m->mesh);
    queue = std::make_unique<ShooterQueue>(*m->mesh, *links);
  }
  void setExitances(const std::vector<double>& exitance) {
    SolverMesh& mesh = *m->mesh;
    EXPECT_EQ(exitance.size(), mesh.solution.surfaces.size());
    for (uint32_t s = 0; s < exitance.size(); ++s) {
      EXPECT_NEAR(m->polygons[mesh.solution.surfaces[s].polygon].area, 1.0, 1e-12);
      mesh.solution.surfaces[s].exitance = Rgb(exitance[s]);
    }
    mesh.resetToEmission();
  }
  int32_t select(double& total) const { return queue->select(total); }
};

TEST(ShooterQueue, PicksTheMostUnshotFluxAndSumsIt) {
  Queue q(4);
  q.setExitances({1.0, 2.5, 4.0, 3.0});
  double total = -1.0;
  EXPECT_EQ(q.select(total), 2);
  EXPECT_NEAR(total, 10.5, 1e-9);
  EXPECT_NEAR(q.queue->totalUnshot(), 10.5, 1e-9);
  // Shot: its flux is gone, and the next largest goes next.
  q.setExitances({1.0, 2.5, 0.0, 3.0});
  EXPECT_EQ(q.select(total), 3);
  EXPECT_NEAR(total, 6.5, 1e-9);
  q.setExitances({5.0, 2.5, 0.0, 3.0});
  EXPECT_EQ(q.select(total), 0);
}

TEST(ShooterQueue, NoneWhenNothingIsUnshot) {
  Queue q(3);
  q.setExitances({0.0, 0.0, 0.0});
  double total = -1.0;
  EXPECT_EQ(q.select(total), -1);
  EXPECT_EQ(total, 0.0);
  EXPECT_EQ(q.queue->totalUnshot(), 0.0);
}

TEST(ShooterQueue, EqualFluxesGoInIndexOrder) {
  Queue q(4);
  double total = 0.0;
  // Exactly equal: the lower index.
  q.setExitances({1.0, 3.0, 3.0, 2.0});
  EXPECT_EQ(q.select(total), 1);
  // A later surface larger by less than 1e-9 relative: still the lower index.
  q.setExitances({1.0, 3.0, 3.0 * (1.0 + 5e-10), 2.0});
  EXPECT_EQ(q.select(total), 1);
  // ... by more: the larger one.
  q.setExitances({1.0, 3.0, 3.0 * (1.0 + 5e-9), 2.0});
  EXPECT_EQ(q.select(total), 2);
  // An earlier surface larger by a hair keeps its turn too.
  q.setExitances({1.0, 3.0 * (1.0 + 5e-10), 3.0, 2.0});
  EXPECT_EQ(q.select(total), 1);
}

// While a shooting loop keeps the tallies, select reads them: what it sees is what was marked.
TEST(ShooterQueue, ReadsTheTalliesWhileTheyAreKept) {
  Queue q(3);
  q.setExitances({1.0, 2.0, 3.0});
  SolverMesh& mesh = *q.m->mesh;
  mesh.tallies.start(mesh.solution.surfaces.size());
  mesh.solution.hierarchies[0].elements[0].unshot = Rgb(4.0);
  mesh.markDirty(0);
  double total = 0.0;
  EXPECT_EQ(q.select(total), 0);
  EXPECT_NEAR(total, 9.0, 1e-9);
  mesh.tallies.stop(true);
}

}  // namespace
}  // namespace rad
