// The stiff tail (solver/geometric_tail.h): sweeps and the extrapolated series against the flux
// balance of a closed room, E_mean = Φ / (S (1 − ρ)), per channel, and never where rounds are
// not stiff.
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

constexpr double kFlux = 1000.0;  // lm, white
const Vec3 kRoom(4, 3, 5);
const Vec3 kLight(1.7, 2.1, 3.2);

// A coarse mesh and one pass: the balance is global, and the tail's sweeps are what is tested.
BakeOptions coarse(UnshotLight unshot) {
  BakeOptions o;
  o.oracle_tolerance = 1e-2;
  o.min_element_size = 1.0;
  o.passes = 1;
  o.unshot_light = unshot;
  return o;
}

std::unique_ptr<test::SolvedScene> closedRoom(const Rgb& rho, const BakeOptions& o) {
  Scene scene;
  Material m;
  m.name = "walls";
  m.reflectance = rho;
  scene.materials.push_back(m);
  addClosedBox(scene, {0, 0, 0}, kRoom, 0);
  scene.lights.push_back(test::pointLight(kLight, kFlux / (4.0 * std::numbers::pi)));
  return test::solveScene(std::move(scene), o);
}

// Area-weighted mean irradiance of every leaf, per channel.
Rgb meanLeafIrradiance(const test::SolvedScene& s) {
  const Solution& sol = s.solver->solution();
  Rgb sum(0.0);
  double area = 0.0;
  for (uint32_t i = 0; i < sol.surfaces.size(); ++i) {
    const Frame& f = s.polygons[sol.surfaces[i].polygon].frame;
    for (const Element& e : sol.hierarchy(i)->elements)
      if (e.isLeaf()) {
        sum += elementArea(f, e) * e.coverage * e.irradiance;
        area += elementArea(f, e) * e.coverage;
      }
  }
  return sum / area;
}

// Each channel bounces 1/(1 − ρ_c) times: 33, 20 and 10 times here, so one scale for all would
// be wrong by up to three times in blue. On the same mesh, the tail must read what shooting alone
// reads at a residual of 1e-5 (988 shots against 34 when measured), channel by channel within
// 0.1%, and both the balance within 1.5% (what the coarse mesh's transfers lose: 0.9906 to 0.9914).
TEST(GeometricTail, AColouredStiffRoomReadsTheConvergedSolveChannelByChannel) {
  const Rgb rho(0.97, 0.95, 0.9);
  const auto s = closedRoom(rho, coarse(UnshotLight::geometric_tail));
  BakeOptions shot_out = coarse(UnshotLight::ignored);
  shot_out.residual = 1e-5;
  const auto converged = closedRoom(rho, shot_out);
  ASSERT_TRUE(s->stats.converged);
  ASSERT_TRUE(converged->stats.converged);
  EXPECT_TRUE(s->stats.tail_extrapolated);
  EXPECT_GE(s->stats.tail_sweeps, 2u);
  EXPECT_LT(s->stats.shots, converged->stats.shots / 10);
  const Rgb mean = meanLeafIrradiance(*s), reference = meanLeafIrradiance(*converged);
  const double area = test::boxArea(kRoom.x, kRoom.y, kRoom.z);
  for (int c = 0; c < 3; ++c) {
    const double expected = test::closedRoomMeanLux(kFlux, area, rho[c]);
    std::printf("[ measured ] channel %d (rho %.2f): tail %.4f, converged %.4f of the balance; %zu shots against %zu\n",
                c, rho[c], mean[c] / expected, reference[c] / expected, s->stats.shots, converged->stats.shots);
    EXPECT_NEAR(mean[c] / reference[c], 1.0, 1e-3) << "channel " << c;
    EXPECT_NEAR(mean[c] / expected, 1.0, 0.015) << "channel " << c;
  }
  // Nothing is left unshot but what was too small to sweep.
  EXPECT_LT(s->stats.unshot_at_stop_lm, 1e-6 * s->stats.injected_flux_lm);
}

// The reflected light in a stiff closed room is uniform but for the first bounce: every leaf's
// irradiance less its direct light lies within 1% of the balance plus the first bounce's
// unevenness (ρ times the largest direct illuminance, I/0.9² under the light).
TEST(GeometricTail, TheSeriesIsSpreadAsTheSweepsTransfersGiveIt) {
  const double rho = 0.99;
  const auto s = closedRoom(Rgb(rho), coarse(UnshotLight::geometric_tail));
  ASSERT_TRUE(s->stats.tail_extrapolated);
  const double expected = test::closedRoomMeanLux(kFlux, test::boxArea(kRoom.x, kRoom.y, kRoom.z), rho);
  const double first_bounce = rho * kFlux / (4.0 * std::numbers::pi) / (0.9 * 0.9);
  for (const auto& [x, n] : {std::pair{Vec3(2, 0, 2.5), Vec3(0, 1, 0)}, std::pair{Vec3(0.2, 0, 4.8), Vec3(0, 1, 0)},
                             std::pair{Vec3(1.7, 3, 3.2), Vec3(0, -1, 0)}, std::pair{Vec3(0, 1.5, 0.3), Vec3(1, 0, 0)},
                             std::pair{Vec3(4, 2.8, 4.7), Vec3(-1, 0, 0)}, std::pair{Vec3(3, 1, 0), Vec3(0, 0, 1)}}) {
    const Vec3 d = kLight - x;
    const double r2 = glm::dot(d, d);
    const double direct = kFlux / (4.0 * std::numbers::pi) * std::max(0.0, glm::dot(n, d)) / std::sqrt(r2) / r2;
    EXPECT_NEAR(s->luxAt(x, n) - direct, expected, 0.01 * expected + first_bounce) << x.x << "," << x.y << "," << x.z;
  }
}

// At ρ = 0.5 a round keeps far less than 80% of the unshot light: shooting as before, the
// ambient estimate at the end, and the same answer as `unshot_light: ambient`.
TEST(GeometricTail, RoundsThatAreNotStiffNeverSweep) {
  const auto tail = closedRoom(Rgb(0.5), coarse(UnshotLight::geometric_tail));
  const auto ambient = closedRoom(Rgb(0.5), coarse(UnshotLight::ambient));
  EXPECT_EQ(tail->stats.tail_sweeps, 0u);
  EXPECT_FALSE(tail->stats.tail_extrapolated);
  EXPECT_TRUE(tail->stats.ambient_applied);
  EXPECT_EQ(tail->stats.shots, ambient->stats.shots);
  EXPECT_DOUBLE_EQ(meanLeafIrradiance(*tail).g, meanLeafIrradiance(*ambient).g);
}

}  // namespace
}  // namespace rad
