// Stiff rooms: reflectance near 1, where each lumen bounces ~1/(1 − ρ) times and any energy the
// solver loses or creates per shot is multiplied by that. The reference is the flux balance of a
// closed room, E_mean = Φ / (S (1 − ρ)).
#include "engine/bake.h"
#include "engine/scene/gltf_import.h"
#include "tests/stability/room_gltf.h"
#include "tests/stability/stability_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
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
// finest, a loose oracle) and one pass answer it: at ρ = 0.999 the room needs ~15 000 shots,
// 30 s at this mesh and several minutes at the default one. `residual`: the unshot fraction left
// leaves a deficit of about residual × ρ of the mean (that power would still bounce 1/(1 − ρ)
// times), so it is set well inside the tolerance.
std::unique_ptr<test::SolvedScene> solveStiffRoom(double rho, double residual) {
  BakeOptions options;
  options.residual = residual;
  options.oracle_tolerance = 1e-2;
  options.min_element_size = 2.0;
  options.passes = 1;
  // A guard against a hang, not a speed target: the ρ = 0.999 room takes ~25 s alone, and CI's
  // parallel ctest on a shared machine stopped it at 120 s 4% short of its 15 900 shots.
  options.time_limit_s = 900.0;
  auto s = test::solveScene(stiffRoom(rho), options);
  EXPECT_TRUE(s->stats.converged) << "stopped at unshot fraction " << s->stats.convergence.back().unshot_fraction
                                  << " after " << s->stats.shots << " shots";
  return s;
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
  const auto s = solveStiffRoom(0.99, 1e-3);
  EXPECT_NEAR(measuredMean(*s, 0.99) / expectedMean(0.99), 1.0, 0.01);
  expectStableAndBelowTheClosedForm(*s, 0.99, 0.01);
}

// Before the closure 0.9454 of the closed form on this mesh (0.778 at the default mesh, where
// this room does not converge in 120 s here); with it 0.9919 (15 888 shots, about 25 s).
TEST(StiffRoom, Reflectance0999MeetsTheFluxBalance) {
  const auto s = solveStiffRoom(0.999, 5e-3);
  EXPECT_NEAR(measuredMean(*s, 0.999) / expectedMean(0.999), 1.0, 0.05);
  expectStableAndBelowTheClosedForm(*s, 0.999, 0.05);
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
