// SurfaceTallies: each surface's unshot flux (exitance × area for an unshot surface) and
// element count, counted at start and again only where marked; stop(true) catches a change
// that was not marked.
#include "engine/solver/surface_tallies.h"

#include "engine/mesh/hierarchy.h"
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solver/solver_mesh_fixture.h"

#include <gtest/gtest.h>

#include <numbers>
#include <stdexcept>

namespace rad {
namespace {

// A 1 m × 1 m square of luminance 1/π (exitance 1: 1 lm unshot) and a 2 m × 1 m one of 2/π
// (4 lm), apart.
std::unique_ptr<test::MeshScene> twoEmitters() {
  Scene scene;
  test::addQuad(scene, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0},
                test::addMaterial(scene, 0.5, 1.0 / std::numbers::pi));
  test::addQuad(scene, {3, 0, 0}, {3, 0, 1}, {5, 0, 1}, {5, 0, 0},
                test::addMaterial(scene, 0.5, 2.0 / std::numbers::pi));
  return test::meshScene(std::move(scene));
}

// Splits the root of `surface` into its four children (the function unchanged).
void splitRoot(test::MeshScene& m, uint32_t surface) {
  const SolverMesh& mesh = *m.mesh;
  splitElement(m.hierarchy(surface), 0, m.frameOf(surface), mesh.root_pieces[mesh.solution.surfaces[surface].polygon],
               mesh.options.strip_aspect);
}

TEST(SurfaceTallies, StartCountsEverySurface) {
  auto m = twoEmitters();
  SurfaceTallies& t = m->mesh->tallies;
  EXPECT_FALSE(t.live());
  t.start(2);
  EXPECT_TRUE(t.live());
  ASSERT_EQ(t.unshotLumens().size(), 2u);
  EXPECT_NEAR(t.unshotLumens()[0], 1.0, 1e-9);
  EXPECT_NEAR(t.unshotLumens()[1], 4.0, 1e-9);
  EXPECT_EQ(t.elementTotal(), 2u);  // two roots
  t.stop(true);
  EXPECT_FALSE(t.live());
}

TEST(SurfaceTallies, AMarkedChangeIsCountedAgainAndAnUnmarkedOneIsNot) {
  auto m = twoEmitters();
  SurfaceTallies& t = m->mesh->tallies;
  t.start(2);
  // Surface 1 shot half its light and split its root: marked.
  splitRoot(*m, 1);
  for (Element& e : m->hierarchy(1).elements) e.unshot *= 0.5;
  m->mesh->markDirty(1);
  EXPECT_NEAR(t.unshotLumens()[1], 2.0, 1e-9);
  EXPECT_EQ(t.elementTotal(), 1u + 5u);
  EXPECT_EQ(m->mesh->meshElements(), 6u);  // the mesh's count reads the tallies
  // Surface 0 changed without a mark: the tally still holds what was counted.
  m->hierarchy(0).elements[0].unshot = Rgb(0.0);
  EXPECT_NEAR(t.unshotLumens()[0], 1.0, 1e-9);
  // Marked now: counted again.
  t.markChanged(0);
  EXPECT_EQ(t.unshotLumens()[0], 0.0);
  EXPECT_NO_THROW(t.stop(true));
}

TEST(SurfaceTallies, StopWithTheCheckThrowsOnAnUnmarkedChange) {
  auto m = twoEmitters();
  SurfaceTallies& t = m->mesh->tallies;
  t.start(2);
  m->hierarchy(1).elements[0].unshot = Rgb(0.25);
  EXPECT_THROW(t.stop(true), std::logic_error);
}

TEST(SurfaceTallies, StopWithTheCheckThrowsOnAnUnmarkedSplit) {
  // The element count alone changed (the function did not).
  auto m = twoEmitters();
  SurfaceTallies& t = m->mesh->tallies;
  t.start(2);
  splitRoot(*m, 0);
  EXPECT_THROW(t.stop(true), std::logic_error);
}

TEST(SurfaceTallies, StopWithoutTheCheckDoesNotLook) {
  auto m = twoEmitters();
  SurfaceTallies& t = m->mesh->tallies;
  t.start(2);
  m->hierarchy(1).elements[0].unshot = Rgb(0.25);
  EXPECT_NO_THROW(t.stop(false));
  EXPECT_FALSE(t.live());
  // Not live: the mesh reads the hierarchies themselves.
  EXPECT_NEAR(m->mesh->unshotOfEverySurface()[1], 0.25 * 2.0, 1e-9);
}

}  // namespace
}  // namespace rad
