// Refiner::transfer, one shot: from a uniformly emitting surface of radiosity B and area A the
// receiver gathers F A B, so received over shot flux is the form factor (Howell's closed forms);
// the scale it returns keeps the shot's sum at most 1 and closes an enclosed shooter's.
#include "engine/solver/refinement.h"

#include "engine/mesh/hierarchy.h"
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solver/solver_mesh_fixture.h"

#include <gtest/gtest.h>

#include <numbers>

namespace rad {
namespace {

using test::addMaterial;
using test::addQuad;

// Luminance 1/π: exitance (radiosity) 1 lm/m².
uint32_t addEmitter(Scene& scene) { return addMaterial(scene, 0.0, 1.0 / std::numbers::pi); }

// The flux the receiver gathered in this shot, over every level (lm): Σ gathered × area inside.
double gatheredLumens(const test::MeshScene& m, uint32_t surface) {
  const Frame& f = m.frameOf(surface);
  double flux = 0.0;
  for (const Element& e : m.mesh->solution.hierarchies[surface].elements)
    flux += luminance(e.gathered) * elementArea(f, e) * e.coverage;
  return flux;
}

struct Shot {
  double scale = 0.0;
  std::vector<double> received;  // per receiver, lm
  SolveStats stats;
};

// One shot of `shooter`'s emission to `receivers`, refined to the default tolerance of the
// shot's own flux (the first shot of a scene lit by it alone).
Shot shoot(test::MeshScene& m, uint32_t shooter, const std::vector<uint32_t>& receivers, bool enclosed,
           double shot_flux) {
  Refiner refiner(*m.mesh);
  Shot shot;
  shot.scale = refiner.transfer(shooter, receivers, m.mesh->receiverBlocks(receivers), enclosed, shot_flux, nullptr,
                                nullptr, shot.stats);
  for (uint32_t r : receivers) shot.received.push_back(gatheredLumens(m, r));
  EXPECT_GT(refiner.refinedInteractions(), 0u);
  return shot;
}

// A unit emitter (exitance 1: shot flux 1 lm) and a unit receiver given by their corners.
double formFactor(const Vec3 (&emitter)[4], const Vec3 (&receiver)[4]) {
  Scene scene;
  const uint32_t e = addEmitter(scene), r = addMaterial(scene, 0.0);
  addQuad(scene, emitter[0], emitter[1], emitter[2], emitter[3], e);
  addQuad(scene, receiver[0], receiver[1], receiver[2], receiver[3], r);
  auto m = test::meshScene(std::move(scene));
  const Shot shot = shoot(*m, m->surfaceOf(e), {m->surfaceOf(r)}, false, 1.0);
  // An open pair: nothing to clamp, nothing to close.
  EXPECT_EQ(shot.scale, 1.0);
  EXPECT_EQ(shot.stats.closed_shots, 0u);
  EXPECT_NEAR(shot.stats.max_raw_form_factor_sum, shot.received[0], 1e-9);
  return shot.received[0] / 1.0;
}

TEST(Refiner, ParallelCoaxialUnitSquaresAtUnitDistance) {
  const Vec3 emitter[4] = {{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}};   // facing −z
  const Vec3 receiver[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};  // facing +z
  EXPECT_NEAR(formFactor(emitter, receiver) / 0.19982, 1.0, 2e-3);
}

TEST(Refiner, PerpendicularUnitSquaresSharingAnEdge) {
  const Vec3 emitter[4] = {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}};   // y = 0, facing +y
  const Vec3 receiver[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};  // z = 0, facing +z
  EXPECT_NEAR(formFactor(emitter, receiver) / 0.20004, 1.0, 2e-3);
}

TEST(Refiner, AnOpenPairCalledEnclosedIsNotClosed) {
  // A deficit of 0.8 is no quadrature error: the shot is left as it is.
  Scene scene;
  const uint32_t e = addEmitter(scene), r = addMaterial(scene, 0.0);
  addQuad(scene, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, e);
  addQuad(scene, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, r);
  auto m = test::meshScene(std::move(scene));
  const Shot shot = shoot(*m, m->surfaceOf(e), {m->surfaceOf(r)}, true, 1.0);
  EXPECT_EQ(shot.scale, 1.0);
  EXPECT_EQ(shot.stats.closed_shots, 0u);
}

// A closed box's floor emits: its form factors to the other five faces sum to 1, and the
// enclosed shot is scaled to deliver exactly that.
TEST(Refiner, AnEnclosedShotDeliversAllItsLight) {
  Scene scene;
  const uint32_t e = addEmitter(scene), walls = addMaterial(scene, 0.0);
  test::addClosedBox(scene, {0, 0, 0}, {1, 1, 1}, walls);
  // The floor (the first quad addClosedBox adds) emits.
  scene.triangles[0].material = scene.triangles[1].material = e;
  auto m = test::meshScene(std::move(scene));
  ASSERT_EQ(m->mesh->solution.surfaces.size(), 6u);
  const uint32_t floor = m->surfaceOf(e);
  std::vector<uint32_t> receivers;
  for (uint32_t s = 0; s < 6; ++s)
    if (s != floor) receivers.push_back(s);
  const Shot shot = shoot(*m, floor, receivers, true, 1.0);
  double sum = 0.0;
  for (double r : shot.received) sum += r;
  EXPECT_NEAR(sum, 1.0, 2e-3);
  EXPECT_NEAR(shot.scale * sum, 1.0, 1e-12);
  EXPECT_NEAR(shot.stats.max_form_factor_sum, 1.0, 1e-12);
  // The opposite face of a unit cube: 0.19982; each of the four sides, perpendicular and
  // sharing an edge: 0.20004 (0.19982 + 4 × 0.20004 = 1).
  for (size_t i = 0; i < receivers.size(); ++i) {
    const bool ceiling = m->polygons[m->mesh->solution.surfaces[receivers[i]].polygon].normal.y < -0.5;
    EXPECT_NEAR(shot.received[i] / (ceiling ? 0.19982 : 0.20004), 1.0, 2e-3) << "receiver " << i;
  }
}

// Coincident receivers (the floor twice over) take the shooter's light twice: the raw sum is
// 2 F > 1, and the scale brings it back to 1.
TEST(Refiner, ClampsAFormFactorSumAboveOne) {
  Scene scene;
  const uint32_t e = addEmitter(scene), floor_m = addMaterial(scene, 0.0);
  addQuad(scene, {-0.5, 1, -0.5}, {0.5, 1, -0.5}, {0.5, 1, 0.5}, {-0.5, 1, 0.5}, e);  // facing −y
  addQuad(scene, {-3, 0, -3}, {-3, 0, 3}, {3, 0, 3}, {3, 0, -3}, floor_m);             // facing +y
  auto m = test::meshScene(std::move(scene), BakeOptions{}, nullptr, [&](std::vector<Polygon>& polygons) {
    for (size_t i = 0, n = polygons.size(); i < n; ++i)
      if (polygons[i].material == floor_m) polygons.push_back(polygons[i]);
  });
  ASSERT_EQ(m->mesh->solution.surfaces.size(), 3u);
  const uint32_t shooter = m->surfaceOf(e);
  std::vector<uint32_t> receivers;
  for (uint32_t s = 0; s < 3; ++s)
    if (s != shooter) receivers.push_back(s);
  const Shot shot = shoot(*m, shooter, receivers, false, 1.0);
  // Each copy: F of a unit square to a 6 m × 6 m floor 1 m below it; at the centre the corner
  // formula gives 4 × 0.229 = 0.916, less towards the edges.
  for (double r : shot.received) {
    EXPECT_GT(r, 0.8);
    EXPECT_LT(r, 0.92);
  }
  const double raw = shot.received[0] + shot.received[1];
  EXPECT_NEAR(shot.stats.max_raw_form_factor_sum, raw, 1e-9);
  EXPECT_NEAR(shot.scale, 1.0 / raw, 1e-12);
  EXPECT_NEAR(shot.stats.max_form_factor_sum, 1.0, 1e-12);
  EXPECT_EQ(shot.stats.max_form_factor_surface, shooter);
}

}  // namespace
}  // namespace rad
