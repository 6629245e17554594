// Directional lightmaps' texels against closed forms: the dominant direction D = Σ E_j ω_j / Σ E_j
// of two point lights by the inverse-square law, the overcast sky's 5/7 straight up, reflected
// light arriving from the wall that reflects it, and the shading recipe of docs/outputs.md exact
// under one light at any normal.
#include "engine/output/texel_irradiance.h"
#include "engine/scene/luminaire.h"

#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solved_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace rad {
namespace {

// Irradiance (lux) of `candela` at `light` on a surface of normal n at x, 0 behind it.
double inverseSquare(double candela, const Vec3& light, const Vec3& x, const Vec3& n) {
  const Vec3 d = light - x;
  const double r = glm::length(d);
  return candela * std::max(0.0, glm::dot(n, d) / r) / (r * r);
}

uint32_t floorSurface(const test::SolvedScene& s) {
  for (uint32_t i = 0; i < s.polygons.size(); ++i)
    if (s.polygons[i].normal.y > 0.99 && std::abs(s.polygons[i].plane_d) < 1e-9)
      return uint32_t(s.solver->solution().surface_of.at(i)[0]);
  ADD_FAILURE() << "no floor";
  return 0;
}

std::vector<TexelSite> floorSites(const test::SolvedScene& s, uint32_t surface, const std::vector<Vec3>& points) {
  const Frame& frame = s.polygons[s.solver->solution().surfaces[surface].polygon].frame;
  std::vector<TexelSite> sites;
  for (const Vec3& x : points) sites.push_back(TexelSite{frame.local(x)});
  return sites;
}

std::vector<Vec3> gridOnFloor(double lo, double hi, int n) {
  std::vector<Vec3> points;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      points.emplace_back(lo + (hi - lo) * (i + 0.5) / n, 0.0, lo + (hi - lo) * (j + 0.5) / n);
  return points;
}

BakeOptions quickSolve() {
  BakeOptions options;
  options.residual = 0.05;
  options.passes = 1;
  return options;
}

TEST(TexelDirections, TwoLampsGiveTheirIrradianceWeightedMeanDirection) {
  // A black floor: only the lamps' own light arrives.
  Scene scene;
  const uint32_t black = test::addMaterial(scene, 0.0);
  test::addQuad(scene, Vec3(0, 0, 0), Vec3(0, 0, 4), Vec3(4, 0, 4), Vec3(4, 0, 0), black);
  const Vec3 a(0.8, 1.5, 1.1), b(3.1, 0.9, 2.7);
  scene.lights.push_back(test::pointLight(a, 100.0));
  scene.lights.push_back(test::pointLight(b, 40.0));
  const auto s = test::solveScene(scene);
  const uint32_t floor = floorSurface(*s);
  const auto points = gridOnFloor(0.1, 3.9, 7);
  const GatheredTexels texels(s->scene, s->polygons, s->solver->solution(), *s->vis, true);
  const auto d = texels.directions(floor, floorSites(*s, floor, points));
  const auto e = texels.evaluate(floor, floorSites(*s, floor, points));
  const Vec3 up(0, 1, 0);
  double worst = 0.0;
  for (size_t k = 0; k < points.size(); ++k) {
    const Vec3& x = points[k];
    const double ea = inverseSquare(100.0, a, x, up), eb = inverseSquare(40.0, b, x, up);
    const Vec3 exact = (ea * glm::normalize(a - x) + eb * glm::normalize(b - x)) / (ea + eb);
    worst = std::max(worst, glm::length(d[k] - exact));
    EXPECT_NEAR(luminance(e[k]) / (ea + eb), 1.0, 1e-3);
  }
  EXPECT_LT(worst, 1e-3);
}

TEST(TexelDirections, TheRecipeShadesAnyNormalExactlyUnderOneLamp) {
  // E(n') = E [(1 − s) + s max(0, n'·d) / (n·d)], s = |D|, d = D / s (docs/outputs.md): under
  // one lamp s = 1, so the recipe is Lambert's law at the perturbed normal.
  Scene scene;
  const uint32_t black = test::addMaterial(scene, 0.0);
  test::addQuad(scene, Vec3(0, 0, 0), Vec3(0, 0, 4), Vec3(4, 0, 4), Vec3(4, 0, 0), black);
  const Vec3 lamp(2.2, 1.2, 1.7);
  scene.lights.push_back(test::pointLight(lamp, 100.0));
  const auto s = test::solveScene(scene);
  const uint32_t floor = floorSurface(*s);
  const auto points = gridOnFloor(0.2, 3.8, 5);
  const auto sites = floorSites(*s, floor, points);
  const GatheredTexels texels(s->scene, s->polygons, s->solver->solution(), *s->vis, true);
  const auto d = texels.directions(floor, sites);
  const auto e = texels.evaluate(floor, sites);
  const Vec3 up(0, 1, 0);
  double worst = 0.0;
  for (size_t k = 0; k < points.size(); ++k) {
    const double share = glm::length(d[k]);
    EXPECT_NEAR(share, 1.0, 1e-3);  // the texels' reflected light on a black floor: a reconstruction residual
    const Vec3 dir = d[k] / share;
    for (const Vec3 tilt : {Vec3(0.3, 1, 0), Vec3(-0.5, 1, 0.4), Vec3(0, 1, -0.8)}) {
      const Vec3 n = glm::normalize(tilt);
      const double recipe =
          luminance(e[k]) * ((1.0 - share) + share * std::max(0.0, glm::dot(n, dir)) / glm::dot(up, dir));
      const double exact = inverseSquare(100.0, lamp, points[k], n);
      worst = std::max(worst, std::abs(recipe - exact) / inverseSquare(100.0, lamp, points[k], up));
    }
  }
  EXPECT_LT(worst, 1e-3);
}

TEST(TexelDirections, AnOpenFloorUnderTheOvercastSkyLooksUpWithFiveSevenths) {
  // L(θ) = L_z (1 + 2 cos θ) / 3: D = ∫ L cos² dω / ∫ L cos dω = (1/3 + 1/2) / (1/2 + 2/3) = 5/7.
  Scene scene;
  const uint32_t black = test::addMaterial(scene, 0.0);
  test::addQuad(scene, Vec3(-10, 0, -10), Vec3(-10, 0, 10), Vec3(10, 0, 10), Vec3(10, 0, -10), black);
  scene.sky = overcastSky(10000.0);
  const auto s = test::solveScene(scene, quickSolve());
  const uint32_t floor = floorSurface(*s);
  const std::vector<Vec3> points{Vec3(0, 0, 0), Vec3(3.3, 0, -4.1), Vec3(-6, 0, 2)};
  const GatheredTexels texels(s->scene, s->polygons, s->solver->solution(), *s->vis, true);
  for (const Vec3& d : texels.directions(floor, floorSites(*s, floor, points))) {
    EXPECT_NEAR(d.y, 5.0 / 7.0, 2e-3);
    EXPECT_LT(std::hypot(d.x, d.z), 1e-3);
  }
}

TEST(TexelDirections, ReflectedLightComesFromTheWallThatReflectsIt) {
  // A spot lights a white wall at x = 4 and not the black floor: the floor's light is the wall's
  // reflection, so its direction points at the lit patch (centred at y = 2 on the wall), up and
  // toward +x, symmetric in z. A floor pointing straight up (the uniform hemisphere's 2/3 n, what
  // a gather that saw nothing would give) is 45° off.
  Scene scene;
  const uint32_t black = test::addMaterial(scene, 0.0);
  const uint32_t white = test::addMaterial(scene, 0.8);
  test::addQuad(scene, Vec3(0, 0, 0), Vec3(0, 0, 4), Vec3(4, 0, 4), Vec3(4, 0, 0), black);
  test::addQuad(scene, Vec3(4, 0, 0), Vec3(4, 0, 4), Vec3(4, 4, 4), Vec3(4, 4, 0), white);  // faces −x
  PunctualLight spot = test::pointLight(Vec3(2, 2, 2), 2000.0);
  spot.type = LightType::spot;
  spot.direction = Vec3(1, 0, 0);
  spot.inner_cone = 0.4;
  spot.outer_cone = 0.5;  // 29°: the floor (45° and more off the axis) is outside
  scene.lights.push_back(spot);
  const auto s = test::solveScene(scene);
  const uint32_t floor = floorSurface(*s);
  const std::vector<Vec3> points{Vec3(2.0, 0, 2.0), Vec3(2.5, 0, 2.0), Vec3(1.5, 0, 2.0)};
  const GatheredTexels texels(s->scene, s->polygons, s->solver->solution(), *s->vis, true);
  const auto sites = floorSites(*s, floor, points);
  const auto e = texels.evaluate(floor, sites);
  const auto d = texels.directions(floor, sites);
  for (size_t k = 0; k < points.size(); ++k) {
    ASSERT_GT(luminance(e[k]), 1.0) << "the wall's reflection reaches the floor";
    const Vec3 to_patch = glm::normalize(Vec3(4, 2, 2) - points[k]);
    const double angle = std::acos(std::clamp(glm::dot(glm::normalize(d[k]), to_patch), -1.0, 1.0));
    EXPECT_LT(angle, 15.0 * std::numbers::pi / 180.0) << "D (" << d[k].x << ", " << d[k].y << ", " << d[k].z << ")";
    EXPECT_LT(std::abs(d[k].z), 0.05);
    EXPECT_GT(glm::length(d[k]), 0.7) << "one lit patch: most of the light from one direction";
  }
}

}  // namespace
}  // namespace rad
