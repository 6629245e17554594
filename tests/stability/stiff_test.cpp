// Stiff rooms: reflectance near 1, where each lumen bounces ~1/(1 − ρ) times and any energy the
// solver loses or creates per shot is multiplied by that. The reference is the flux balance of a
// closed room, E_mean = Φ / (S (1 − ρ)).
#include "engine/bake.h"
#include "engine/scene/gltf_import.h"
#include "tests/stability/room_gltf.h"
#include "tests/stability/stability_checks.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <optional>
#include <string>

namespace rad {
namespace {

using test::addClosedBox;
using test::addMaterial;

constexpr double kFlux = 1000.0;  // lm
const Vec3 kRoom(4, 3, 5);
const Vec3 kLight(1.7, 2.1, 3.2);

Scene stiffRoom(double rho) {
  Scene scene;
  addClosedBox(scene, {0, 0, 0}, kRoom, addMaterial(scene, rho));
  scene.lights.push_back(test::pointLight(kLight, kFlux / (4.0 * std::numbers::pi)));
  return scene;
}

// Direct illuminance of the room's point light at a wall point (nothing in the room shadows it).
double directLux(const Vec3& x, const Vec3& n) {
  const Vec3 d = kLight - x;
  const double r2 = glm::dot(d, d);
  return kFlux / (4.0 * std::numbers::pi) * std::max(0.0, glm::dot(n, d)) / std::sqrt(r2) / r2;
}

// The mean is a global balance that neither the mesh nor the order effect changes (see
// FluxBalance in tests/engine/solver/shooting_solver_test.cpp), so a coarse mesh (2 m elements at the
// finest, a loose oracle) and one pass answer it. Shooting alone needed ~15 000 shots at
// ρ = 0.999 (25 s at this mesh, minutes at the default one); the geometric tail
// (engine/solver/geometric_tail.h) stops after a few sweeps. `residual` sets the tail's test too
// (a tenth of it).
std::unique_ptr<test::SolvedScene> solveStiffRoom(double rho, std::optional<double> residual, BakeOptions options) {
  options.residual = residual;
  // A guard against a hang, not a speed target (the default options' ρ = 0.999 room: ~10 s).
  options.time_limit_s = 900.0;
  auto s = test::solveScene(stiffRoom(rho), options);
  EXPECT_TRUE(s->stats.converged) << "stopped at unshot fraction " << s->stats.convergence.back().unshot_fraction
                                  << " after " << s->stats.shots << " shots";
  return s;
}

BakeOptions coarse() {
  BakeOptions options;
  options.oracle_tolerance = 1e-2;
  options.min_element_size = 2.0;
  options.passes = 1;
  return options;
}

double expectedMean(double rho) {
  return test::closedRoomMeanLux(kFlux, test::boxArea(kRoom.x, kRoom.y, kRoom.z), rho);
}

double measuredMean(const test::SolvedScene& s, double rho) {
  const double mean = test::meanLeafLux(s.solver->solution(), s.polygons);
  test::reportMeasured("rho " + std::to_string(rho) + " mean lux (" + std::to_string(s.stats.shots) + " shots)", mean,
                       expectedMean(rho));
  return mean;
}

// No value that is not finite, and no light made: the mean may fall short of the closed form
// (that is the balance the cases below hold it to) but never pass it, and no point
// reads more than the closed form allows. The light reflected to a point is the room's radiosity
// seen from it; in a stiff room it is uniform but for the first bounce, whose unevenness is at
// most ρ times the largest direct illuminance on a wall (I / 0.9² on the ceiling above the light).
void expectStableAndBelowTheClosedForm(const test::SolvedScene& s, double rho, double tolerance) {
  const double expected = expectedMean(rho);
  EXPECT_LE(measuredMean(s, rho), (1.0 + tolerance) * expected);
  const double peak_direct = kFlux / (4.0 * std::numbers::pi) / (0.9 * 0.9);
  const double first_bounce = rho * peak_direct;
  const struct {
    Vec3 x, n;
  } points[] = {{{2, 0, 2.5}, {0, 1, 0}},         {{0.01, 0, 0.01}, {0, 1, 0}}, {{2, 3, 2.5}, {0, -1, 0}},
                {{1.7, 3, 3.2}, {0, -1, 0}},      {{0, 1.5, 2.5}, {1, 0, 0}},   {{3.99, 2.99, 4.99}, {-1, 0, 0}},
                {{2, 1.5, 0}, {0, 0, 1}},         {{2, 1.5, 2.5}, {0.6, 0.8, 0}}};
  for (const auto& p : points) {
    const double lux = s.luxAt(p.x, p.n);
    ASSERT_TRUE(std::isfinite(lux)) << p.x.x << "," << p.x.y << "," << p.x.z;
    EXPECT_LE(lux - directLux(p.x, p.n), (1.0 + tolerance) * expected + first_bounce)
        << p.x.x << "," << p.x.y << "," << p.x.z;
  }
  const double max_leaf = test::expectFiniteSolution(s.solver->solution());
  EXPECT_LE(max_leaf, (1.0 + tolerance) * expected + first_bounce + peak_direct);
  test::expectEnergyKept(s.stats);
}

// Each shot's form-factor sum is restored to 1 where no light can leave (the Refiner's closure
// of enclosed shooters): without it a small loss per shot is multiplied by the ~1/(1 − ρ) bounces.
TEST(StiffRoom, Reflectance099MeetsTheFluxBalance) {
  const auto s = solveStiffRoom(0.99, 1e-3, coarse());
  EXPECT_NEAR(measuredMean(*s, 0.99) / expectedMean(0.99), 1.0, 0.01);
  expectStableAndBelowTheClosedForm(*s, 0.99, 0.01);
}

// Before the closure 0.9454 of the closed form on this mesh (0.778 at the default mesh, where
// this room did not converge in 120 s here); with it 0.9919 (15 888 shots, about 25 s); with the
// geometric tail 0.9969 (40 shots, 0.1 s).
TEST(StiffRoom, Reflectance0999MeetsTheFluxBalance) {
  const auto s = solveStiffRoom(0.999, 5e-3, coarse());
  EXPECT_NEAR(measuredMean(*s, 0.999) / expectedMean(0.999), 1.0, 0.05);
  expectStableAndBelowTheClosedForm(*s, 0.999, 0.05);
}

// The default options, mesh and residual: the reflected light at every point is the room's
// uniform radiosity but for the first bounce, so it must read the closed form within 1% of it
// plus that bounce's unevenness, above as below; the tail must be what stopped the solve.
TEST(StiffRoom, Reflectance0999ConvergesAtTheDefaultOptions) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto s = solveStiffRoom(0.999, BakeOptions{}.residual, BakeOptions{});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(s->stats.tail_extrapolated);
  std::printf("[ measured ] %zu shots, %zu sweeps, %.1f s\n", s->stats.shots, s->stats.tail_sweeps, seconds);
  const double expected = expectedMean(0.999);
  EXPECT_NEAR(measuredMean(*s, 0.999) / expected, 1.0, 0.01);
  expectStableAndBelowTheClosedForm(*s, 0.999, 0.01);
  const double first_bounce = 0.999 * kFlux / (4.0 * std::numbers::pi) / (0.9 * 0.9);
  for (const Vec3& x : {Vec3(2, 0, 2.5), Vec3(0.5, 0, 4.5), Vec3(2, 3, 0.5), Vec3(3.9, 1, 2.5), Vec3(0, 2.9, 0.1)}) {
    const Vec3 n = x.y == 0 ? Vec3(0, 1, 0) : x.y == 3 ? Vec3(0, -1, 0) : x.x == 0 ? Vec3(1, 0, 0) : Vec3(-1, 0, 0);
    const Vec3 at = x.x == 3.9 ? Vec3(4, x.y, x.z) : x;
    EXPECT_NEAR(s->luxAt(at, n) - directLux(at, n), expected, 0.01 * expected + first_bounce)
        << at.x << "," << at.y << "," << at.z;
  }
}

// A time limit the room cannot converge in: the bake stops, says it did not converge, and its
// warning names the time limit and the unshot fraction it stopped at; what it has is finite.
TEST(StiffRoom, TimeLimitStopsAndSaysWhere) {
  const std::filesystem::path gltf = test::gltfRoom(stiffRoom(0.999)).write("stiff_time_limit");
  BakeOptions options;
  options.residual = 1e-6;
  options.time_limit_s = 1.0;
  options.checkpoint_interval_s = 0.0;
  options.target_texels = 1u << 14;
  const BakeSummary summary = bake(gltf, gltf.parent_path() / "out", options);
  EXPECT_FALSE(summary.converged);
  EXPECT_GT(summary.unshot_fraction, options.residual);
  EXPECT_TRUE(std::isfinite(summary.unshot_fraction));
  const std::string fraction = std::to_string(summary.unshot_fraction);
  bool named = false;
  for (const std::string& w : summary.warnings)
    named = named || (w.find("time limit") != std::string::npos && w.find(fraction) != std::string::npos);
  EXPECT_TRUE(named) << "no warning names the time limit and the unshot fraction " << fraction;
  for (const std::string& w : summary.warnings) std::printf("[ warning  ] %s\n", w.c_str());
  EXPECT_LT(summary.wall_s, 30.0);
}

}  // namespace
}  // namespace rad
