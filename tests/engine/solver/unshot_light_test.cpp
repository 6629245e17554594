// The light still unshot when shooting stops: its ambient estimate against the flux balance of a
// closed room, E_mean = Φ / (S (1 − ρ)), and against a room no light reaches.
#include "engine/solver/solver.h"

#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solved_scene.h"
#include "tests/stability/stability_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace rad {
namespace {

using test::addClosedBox;
using test::addMaterial;

constexpr double kFlux = 1000.0;  // lm
const Vec3 kRoom(4, 3, 5);
const Vec3 kLight(1.7, 2.1, 3.2);

double closedRoomMean(double rho) { return test::closedRoomMeanLux(kFlux, test::boxArea(kRoom.x, kRoom.y, kRoom.z), rho); }

// A coarse mesh and one pass: the mean is a global balance the mesh does not change.
BakeOptions coarse(double residual, UnshotLight unshot) {
  BakeOptions o;
  o.residual = residual;
  o.oracle_tolerance = 1e-2;
  o.min_element_size = 2.0;
  o.passes = 1;
  o.unshot_light = unshot;
  return o;
}

std::unique_ptr<test::SolvedScene> litRoom(double rho, const BakeOptions& o) {
  Scene scene;
  addClosedBox(scene, {0, 0, 0}, kRoom, addMaterial(scene, rho));
  scene.lights.push_back(test::pointLight(kLight, kFlux / (4.0 * std::numbers::pi)));
  return test::solveScene(std::move(scene), o);
}

// At ρ = 0.9 stopped at 5% unshot the interreflected light, nine tenths of the mean, is short by
// about 5%; the ambient term of a closed room of one reflectance is exact, so the bake stopped
// there reads what the same mesh solved to a residual of 1e-5 reads.
TEST(UnshotLight, AClosedRoomStoppedAtFivePercentMeetsTheFluxBalance) {
  const double rho = 0.9, expected = closedRoomMean(rho);
  const auto ignored = litRoom(rho, coarse(0.05, UnshotLight::ignored));
  const auto ambient = litRoom(rho, coarse(0.05, UnshotLight::ambient));
  const auto converged = litRoom(rho, coarse(1e-5, UnshotLight::ignored));
  ASSERT_TRUE(ignored->stats.converged);
  ASSERT_TRUE(ambient->stats.converged);
  ASSERT_TRUE(converged->stats.converged);
  const double mean_ignored = test::meanLeafLux(ignored->solver->solution(), ignored->polygons);
  const double mean_ambient = test::meanLeafLux(ambient->solver->solution(), ambient->polygons);
  const double mean_converged = test::meanLeafLux(converged->solver->solution(), converged->polygons);
  std::printf("[ unshot   ] rho 0.9 at residual 0.05: ignored %.4f, ambient %.4f of the closed form; "
              "at 1e-5 %.4f (%zu shots against %zu)\n",
              mean_ignored / expected, mean_ambient / expected, mean_converged / expected, converged->stats.shots,
              ambient->stats.shots);
  EXPECT_LT(mean_ignored / expected, 0.97);
  EXPECT_NEAR(mean_ambient / expected, 1.0, 0.01);
  EXPECT_NEAR(mean_ambient / mean_converged, 1.0, 0.002);
  // The point query reads the ambient term through the radiosity of what it sees.
  const double floor_ignored = ignored->luxAt({2, 0, 2.5}, {0, 1, 0});
  const double floor_ambient = ambient->luxAt({2, 0, 2.5}, {0, 1, 0});
  EXPECT_GT(floor_ambient - floor_ignored, 0.5 * (mean_ambient - mean_ignored));
  EXPECT_FALSE(ignored->stats.ambient_applied);
  EXPECT_TRUE(ambient->stats.ambient_applied);
  // Stopped at unshot fraction f of the injected flux: U / (P0 − U) = f / (1 − f).
  const double f = ambient->stats.unshot_at_stop_lm / ambient->stats.injected_flux_lm;
  EXPECT_LE(f, 0.05);
  EXPECT_NEAR(ambient->stats.ambient_scale, f / (1.0 - f), 1e-9);
}

// Two closed rooms side by side, the light in one: the other gains nothing from the estimate.
TEST(UnshotLight, ARoomNoLightReachesGainsNothing) {
  Scene scene;
  const uint32_t wall = addMaterial(scene, 0.8);
  addClosedBox(scene, {0, 0, 0}, kRoom, wall);
  addClosedBox(scene, {kRoom.x + 0.2, 0, 0}, {2 * kRoom.x + 0.2, kRoom.y, kRoom.z}, wall);
  scene.lights.push_back(test::pointLight(kLight, kFlux / (4.0 * std::numbers::pi)));
  const auto s = test::solveScene(std::move(scene), coarse(0.05, UnshotLight::ambient));
  ASSERT_TRUE(s->stats.ambient_applied);
  EXPECT_GT(s->stats.ambient_flux_lm, 0.0);
  const Solution& sol = s->solver->solution();
  size_t dark = 0;
  for (uint32_t i = 0; i < sol.surfaces.size(); ++i) {
    if (s->polygons[sol.surfaces[i].polygon].frame.origin.x < kRoom.x + 0.1) continue;
    ++dark;
    for (const Element& e : sol.hierarchy(i)->elements) ASSERT_EQ(luminance(e.irradiance), 0.0);
  }
  EXPECT_EQ(dark, 6u);
}

}  // namespace
}  // namespace rad
