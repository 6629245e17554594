// Extreme scales: a room measured in millimetres or kilometres is the same room. Illuminance is
// flux per area and a furnace's E = π·Le / (1 − ρ) has no length in it, so the lux must not move
// with the unit; a point light far away must follow the inverse-square law. Absolute epsilons
// (ray offsets, minimum sizes, area cut-offs) are what these cases would catch.
#include "tests/stability/stability_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace rad {
namespace {

using test::addClosedBox;
using test::addMaterial;
using test::addQuad;

constexpr double kRho = 0.5, kLe = 100.0;  // cd/m²

// Points of the 4 × 3 × 5 room in metres (scaled with it), with their inward normals: the middle
// of the floor, next to a corner (touching walls), on a wall, on the ceiling, and one in the air
// facing up and sideways.
struct RoomPoint {
  Vec3 x, n;
};
const RoomPoint kPoints[] = {{{2, 0, 2.5}, {0, 1, 0}},      {{0.02, 0, 0.02}, {0, 1, 0}}, {{0, 1.5, 2.5}, {1, 0, 0}},
                             {{2, 3, 1}, {0, -1, 0}},       {{3.9, 0.1, 4.9}, {0, 0, -1}},
                             {{1.5, 1.2, 2}, {0.6, 0.8, 0}}};

// The emitting furnace room scaled by `scale`; lux at kPoints (scaled) and the leaves' mean.
std::vector<double> furnaceLux(double scale) {
  Scene scene;
  addClosedBox(scene, {0, 0, 0}, Vec3(4, 3, 5) * scale, addMaterial(scene, kRho, kLe));
  BakeOptions options;
  options.residual = 1e-4;
  const auto s = test::solveScene(std::move(scene), options);
  EXPECT_TRUE(s->stats.converged);
  std::vector<double> lux;
  for (const RoomPoint& p : kPoints) lux.push_back(s->luxAt(p.x * scale, p.n));
  lux.push_back(test::meanLeafLux(s->solver->solution(), s->polygons));
  test::expectFiniteSolution(s->solver->solution());
  test::expectEnergyKept(s->stats);
  return lux;
}

class Scale : public ::testing::TestWithParam<double> {};

TEST_P(Scale, FurnaceRoomGivesTheSameLux) {
  const double scale = GetParam();
  const double expected = test::furnaceLux(kLe, kRho);
  const std::vector<double> lux = furnaceLux(scale);
  for (size_t i = 0; i < lux.size(); ++i) {
    ASSERT_TRUE(std::isfinite(lux[i])) << "point " << i;
    EXPECT_NEAR(lux[i] / expected, 1.0, 0.01) << "point " << i << " at scale " << scale;
  }
  test::reportMeasured("furnace mean lux at scale " + std::to_string(scale), lux.back(), expected);
}

// The metre room is the reference the issue names; the closed form holds it and the others alike.
INSTANTIATE_TEST_SUITE_P(Units, Scale, ::testing::Values(1e-3, 1.0, 1e3),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return info.param < 0.5 ? std::string("millimetres")
                                                   : info.param > 2 ? std::string("kilometres") : std::string("metres");
                         });

// The same answer point by point at every scale, not only each within 1% of the closed form.
TEST(Scale, MillimetreAndKilometreRoomsMatchTheMetreRoom) {
  const std::vector<double> metre = furnaceLux(1.0);
  for (const double scale : {1e-3, 1e3}) {
    const std::vector<double> other = furnaceLux(scale);
    for (size_t i = 0; i < metre.size(); ++i)
      EXPECT_NEAR(other[i] / metre[i], 1.0, 0.01) << "point " << i << " at scale " << scale;
  }
}

// A 10⁹ cd point light 1 km above a black plane 20 km across: E = I cos θ / d², 1000 lux below
// it, at every distance out to 45° and beyond.
TEST(Scale, KilometreHighLightFollowsTheInverseSquareLaw) {
  constexpr double kCandela = 1e9, kHeight = 1000.0;
  Scene scene;
  const uint32_t black = addMaterial(scene, 0.0);
  addQuad(scene, {-1e4, 0, -1e4}, {-1e4, 0, 1e4}, {1e4, 0, 1e4}, {1e4, 0, -1e4}, black);
  const Vec3 light(0, kHeight, 0);
  scene.lights.push_back(test::pointLight(light, kCandela));
  const auto s = test::solveScene(std::move(scene));
  for (const Vec3 x : {Vec3(0, 0, 0), Vec3(100, 0, 0), Vec3(500, 0, -300), Vec3(-1000, 0, 0), Vec3(2000, 0, 1500),
                       Vec3(-4000, 0, -3000)}) {
    const Vec3 d = light - x;
    const double r = glm::length(d);
    const double expected = kCandela * (kHeight / r) / (r * r);
    const double lux = s->luxAt(x, {0, 1, 0});
    ASSERT_TRUE(std::isfinite(lux));
    EXPECT_NEAR(lux / expected, 1.0, 0.01) << x.x << "," << x.z;
    test::reportMeasured("inverse square at " + std::to_string(x.x) + "," + std::to_string(x.z), lux, expected);
  }
  test::expectFiniteSolution(s->solver->solution());
  test::expectEnergyKept(s->stats);
}

}  // namespace
}  // namespace rad
