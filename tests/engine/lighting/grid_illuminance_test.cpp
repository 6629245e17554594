// engine/lighting/grid_illuminance and daylight_factor: grids read through the point query,
// against closed forms of a point source and of the CIE overcast sky.
#include "engine/lighting/grid_illuminance.h"

#include "engine/lighting/daylight_factor.h"
#include "engine/scene/luminaire.h"
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solved_scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace rad {
namespace {

using test::addMaterial;
using test::addQuad;

// A black ground plane, 200 m wide, at y = 0: it reflects nothing and hides nothing above it.
Scene blackGround() {
  Scene s;
  const uint32_t black = addMaterial(s, 0.0);
  addQuad(s, {-100, 0, -100}, {-100, 0, 100}, {100, 0, 100}, {100, 0, -100}, black);
  return s;
}

TEST(GridIlluminance, CylindricalIlluminanceOfAPointSourceIsItsClosedForm) {
  Scene s = blackGround();
  const Vec3 lamp(0.3, 3.0, -0.2);
  const double candela = 1000.0;
  s.lights.push_back(test::pointLight(lamp, candela));
  const auto solved = test::solveScene(std::move(s));
  CalcGrid g = rectangleGrid({0.5, 1.2, 0.5}, {2.0, 0.0, 0.0}, {0.0, 0.0, 1.5}, 0.5, 0.5);
  g.kind = GridKind::cylindrical;
  g.normal = {0.0, 1.0, 0.0};
  const std::vector<double> lux = gridIlluminance(g, solved->scene, solved->polygons, *solved->vis, solved->solver->solution());
  ASSERT_EQ(lux.size(), 12u);
  for (int j = 0; j < g.nv; ++j)
    for (int i = 0; i < g.nu; ++i) {
      const Vec3 d = lamp - g.point(i, j);
      const double r = glm::length(d), horizontal = std::hypot(d.x, d.z);
      // E_cyl = (1/π) ∫ L sin θ dω, θ from the vertical: I (horizontal / r) / (π r²).
      const double expected = candela * (horizontal / r) / (std::numbers::pi * r * r);
      EXPECT_NEAR(lux[static_cast<size_t>(j * g.nu + i)] / expected, 1.0, 0.015) << i << "," << j;
    }
}

TEST(GridIlluminance, VerticalIlluminanceOfAPointSourceIsItsCosineLaw) {
  Scene s = blackGround();
  const Vec3 lamp(0.0, 2.0, 0.0);
  s.lights.push_back(test::pointLight(lamp, 500.0));
  const auto solved = test::solveScene(std::move(s));
  // A vertical grid in the plane x = 2, u along +y and v along −z: u × v = −x, facing the lamp.
  CalcGrid g = rectangleGrid({2.0, 1.0, 1.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, -2.0}, 0.5, 0.5);
  g.kind = GridKind::vertical;
  ASSERT_NEAR(g.normal.x, -1.0, 1e-12);
  const std::vector<double> lux = gridIlluminance(g, solved->scene, solved->polygons, *solved->vis, solved->solver->solution());
  for (int j = 0; j < g.nv; ++j)
    for (int i = 0; i < g.nu; ++i) {
      const Vec3 d = lamp - g.point(i, j);
      const double r = glm::length(d);
      const double expected = 500.0 * glm::dot(d / r, g.normal) / (r * r);
      EXPECT_NEAR(lux[static_cast<size_t>(j * g.nu + i)], expected, 1e-3 * expected);
    }
}

TEST(DaylightFactor, AnUnobstructedHorizontalPointHasOneHundredPercent) {
  Scene s = blackGround();
  s.sky = overcastSky(10000.0);
  ASSERT_TRUE(skyIsOnlyLight(s));
  const auto solved = test::solveScene(std::move(s));
  CalcGrid g = rectangleGrid({-1.0, 1.0, -1.0}, {2.0, 0.0, 0.0}, {0.0, 0.0, 2.0}, 1.0, 1.0);
  g.normal = {0.0, 1.0, 0.0};
  const std::vector<double> lux = gridIlluminance(g, solved->scene, solved->polygons, *solved->vis, solved->solver->solution());
  for (const double df : daylightFactorPercent(lux, *solved->scene.sky)) EXPECT_NEAR(df, 100.0, 0.2);
}

TEST(DaylightFactor, InsideAClosedBoxItIsZero) {
  Scene s;
  test::addClosedBox(s, {0, 0, 0}, {4, 3, 4}, addMaterial(s, 0.6));
  s.sky = overcastSky(10000.0);
  const auto solved = test::solveScene(std::move(s));
  CalcGrid g = rectangleGrid({0.5, 0.8, 0.5}, {3.0, 0.0, 0.0}, {0.0, 0.0, 3.0});
  g.normal = {0.0, 1.0, 0.0};
  const std::vector<double> lux = gridIlluminance(g, solved->scene, solved->polygons, *solved->vis, solved->solver->solution());
  for (const double df : daylightFactorPercent(lux, *solved->scene.sky)) EXPECT_EQ(df, 0.0);
}

TEST(DaylightFactor, OnlyWhereTheSkyIsTheOnlyLight) {
  Scene s = blackGround();
  EXPECT_FALSE(skyIsOnlyLight(s));
  s.sky = overcastSky(10000.0);
  s.lights.push_back(test::pointLight({0, 2, 0}, 100.0));
  EXPECT_FALSE(skyIsOnlyLight(s));
}

}  // namespace
}  // namespace rad
