// Luminaires and daylight in the direct pass, against the inverse-square law with the
// photometric table read independently, the sun's cosine law and shadow, and the CIE overcast
// sky's closed form.
#include "engine/photometry/ies.h"
#include "engine/photometry/photometry_file.h"
#include "engine/scene/luminaire.h"
#include "engine/scene/polygon.h"
#include "engine/solver/shooting_solver.h"
#include "engine/solver/sky_light.h"
#include "storage/memory_store.h"
#include "tests/engine/photometry_reference.h"
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solved_scene.h"
#include "tests/test_paths.h"

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <numbers>
#include <sstream>

namespace rad {
namespace {

using test::addMaterial;
using test::addQuad;

constexpr double kPi = std::numbers::pi;

struct Solved : test::SolvedScene {
  // The lightmap leaf holding x on the upward-facing surface through it, and its rectangle.
  const Element* leafAt(const Vec3& x, Vec3 corners[2]) const {
    const Solution& s = solver->solution();
    for (uint32_t i = 0; i < s.surfaces.size(); ++i) {
      const Polygon& p = polygons[s.surfaces[i].polygon];
      if (s.surfaces[i].normal.y < 0.999 || std::abs(glm::dot(p.normal, x) - p.plane_d) > 1e-9) continue;
      const Vec2 st = p.frame.local(x);
      if (st.x < 0 || st.x > 1 || st.y < 0 || st.y > 1) continue;
      const Element& e = s.hierarchies[i].leafAt(st.x, st.y);
      corners[0] = p.frame.point(e.s0, e.t0);
      corners[1] = p.frame.point(e.s1, e.t1);
      return &e;
    }
    return nullptr;
  }
};

std::unique_ptr<Solved> solve(Scene scene, SolveStats* stats = nullptr) {
  auto s = test::solveScene<Solved>(std::move(scene));
  if (stats) *stats = s->stats;
  return s;
}

Scene blackFloor(double half = 10.0) {
  Scene scene;
  const uint32_t black = addMaterial(scene, 0.0);
  addQuad(scene, {-half, 0, -half}, {-half, 0, half}, {half, 0, half}, {half, 0, -half}, black);
  return scene;
}

// A node 3 m up whose −Z looks down (−90° about X), turned `spin` about its own Z first.
Mat4 luminaireNode(double spin_deg) {
  Mat4 m = glm::translate(Mat4(1.0), Vec3(0, 3, 0));
  m = glm::rotate(m, -kPi / 2, Vec3(1, 0, 0));
  return glm::rotate(m, spin_deg * kPi / 180.0, Vec3(0, 0, 1));
}

// E = I(C, γ) cos θ / d² with I from the independent lookup; the luminaire's nadir is world
// −Y and its C0 plane points along `c0` (C90 along `c90`), both horizontal unit vectors.
double expectedLux(const test::ReferenceTable& table, const Vec3& light, const Vec3& x, const Vec3& c0, const Vec3& c90) {
  const Vec3 d = x - light;
  const double r = glm::length(d);
  const double gamma = std::acos(-d.y / r) * 180.0 / kPi;
  const double c = std::atan2(glm::dot(d, c90), glm::dot(d, c0)) * 180.0 / kPi;
  return test::referenceIntensity(table, c, gamma) * (-d.y / r) / (r * r);
}

// Mean of the expected illuminance over a leaf's rectangle (16 × 16 midpoints).
double expectedLeafLux(const test::ReferenceTable& table, const Vec3& light, const Vec3 corners[2], const Vec3& c0,
                       const Vec3& c90) {
  double sum = 0.0;
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j < 16; ++j) {
      const Vec3 x(corners[0].x + (i + 0.5) / 16 * (corners[1].x - corners[0].x), 0.0,
                   corners[0].z + (j + 0.5) / 16 * (corners[1].z - corners[0].z));
      sum += expectedLux(table, light, x, c0, c90);
    }
  return sum / 256.0;
}

const Vec3 kFloorPoints[] = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {2, 0, -1.5}, {-2.5, 0, 1}, {1.5, 0, 1.5}, {3, 0, 0.5}, {-0.5, 0, -3}};

TEST(Luminaire, RealIesFileAboveABlackFloorFollowsTheInverseSquareLaw) {
  const auto distribution = std::make_shared<const photometry::PhotometricDistribution>(
      photometry::loadPhotometry(test::testData() / "photometry/ies/mgf_luminar.ies"));
  const test::ReferenceTable table = test::referenceTable(distribution->data());
  Scene scene = blackFloor();
  scene.lights.push_back(photometricLight("luminar", -1, luminaireNode(0.0), distribution, Rgb(1.0), 1.0, "luminar", "test"));
  const auto s = solve(std::move(scene));
  // Unturned: C0 along the node's +X = world +X; C90 along its +Y, which −90° about X takes to world −Z.
  const Vec3 c0(1, 0, 0), c90(0, 0, -1), light(0, 3, 0);
  for (const Vec3& x : kFloorPoints) {
    SCOPED_TRACE(std::to_string(x.x) + "," + std::to_string(x.z));
    const double expected = expectedLux(table, light, x, c0, c90);
    EXPECT_NEAR(s->luxAt(x, {0, 1, 0}) / expected, 1.0, 0.02);
    Vec3 corners[2];
    const Element* leaf = s->leafAt(x, corners);
    ASSERT_NE(leaf, nullptr);
    EXPECT_NEAR(luminance(leaf->irradiance) / expectedLeafLux(table, light, corners, c0, c90), 1.0, 0.02);
  }
}

TEST(Luminaire, TurningTheNodeAboutItsAxisTurnsThePattern) {
  const auto distribution = std::make_shared<const photometry::PhotometricDistribution>(
      photometry::loadPhotometry(test::testData() / "photometry/ies/mgf_luminar.ies"));
  const test::ReferenceTable table = test::referenceTable(distribution->data());
  Scene scene = blackFloor();
  scene.lights.push_back(photometricLight("luminar", -1, luminaireNode(90.0), distribution, Rgb(1.0), 1.0, "luminar", "test"));
  const auto s = solve(std::move(scene));
  // Turned 90° about its Z: C0 now along the old C90 (world −Z), C90 along world −X.
  const Vec3 c0(0, 0, -1), c90(-1, 0, 0), light(0, 3, 0);
  bool moved = false;
  for (const Vec3& x : kFloorPoints) {
    SCOPED_TRACE(std::to_string(x.x) + "," + std::to_string(x.z));
    const double expected = expectedLux(table, light, x, c0, c90);
    EXPECT_NEAR(s->luxAt(x, {0, 1, 0}) / expected, 1.0, 0.02);
    const double unturned = expectedLux(table, light, x, {1, 0, 0}, {0, 0, -1});
    moved = moved || std::abs(unturned / expected - 1.0) > 0.2;
  }
  EXPECT_TRUE(moved) << "the points must tell the two orientations apart";
}

// A beam only in plane C0 (planes every 90°, 0–360): after the node turns +90° about its Z the
// beam falls where the node's +X now points, and not where it pointed before.
TEST(Luminaire, AsymmetricBeamFollowsTheNodesPlusX) {
  std::ostringstream ies;
  ies << "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 7 5 1 2 0 0 0\n1 1 10\n0 15 30 45 60 75 90\n0 90 180 270 360\n";
  for (int h = 0; h < 5; ++h) {
    for (int v = 0; v < 7; ++v) ies << ((h == 0 || h == 4) && v >= 2 && v <= 4 ? 1000 : 0) << " ";
    ies << "\n";
  }
  const auto distribution = std::make_shared<const photometry::PhotometricDistribution>(photometry::parseIes(ies.str(), "beam.ies"));
  for (const double spin : {0.0, 90.0}) {
    Scene scene = blackFloor();
    scene.lights.push_back(photometricLight("beam", -1, luminaireNode(spin), distribution, Rgb(1.0), 1.0, "beam", "test"));
    const auto s = solve(std::move(scene));
    // γ = 45° reaches the floor 3 m out from under the light.
    const Vec3 plus_x(3, 0, 0), minus_z(0, 0, -3);
    const double on_axis = 1000.0 * std::cos(kPi / 4) / 18.0;
    if (spin == 0.0) {
      EXPECT_NEAR(s->luxAt(plus_x, {0, 1, 0}) / on_axis, 1.0, 0.01);
      EXPECT_EQ(s->luxAt(minus_z, {0, 1, 0}), 0.0);
    } else {
      EXPECT_NEAR(s->luxAt(minus_z, {0, 1, 0}) / on_axis, 1.0, 0.01);
      EXPECT_EQ(s->luxAt(plus_x, {0, 1, 0}), 0.0);
    }
  }
}

// TILT data: the lamp gives full output hanging straight down and half when its nadir is
// horizontal; a node turned to aim sideways gets the factor at 90°.
TEST(Luminaire, TiltFactorFollowsTheNodesTilt) {
  const auto d = std::make_shared<const photometry::PhotometricDistribution>(photometry::parseIes(
      "IESNA:LM-63-2002\nTILT=INCLUDE\n1\n3\n0 45 90\n1 0.8 0.5\n1 -1 1 3 1 1 2 0 0 0\n1 1 10\n0 90 180\n0\n100 100 100\n",
      "tilt.ies"));
  const PunctualLight down = photometricLight("d", -1, luminaireNode(0.0), d, Rgb(1.0), 1.0, "t", "test");
  EXPECT_NEAR(luminance(down.intensity), 1.0, 1e-12);
  const Mat4 sideways = glm::translate(Mat4(1.0), Vec3(0, 3, 0));  // unrotated: nadir −Z, horizontal
  const PunctualLight side = photometricLight("s", -1, sideways, d, Rgb(1.0), 1.0, "t", "test");
  EXPECT_NEAR(luminance(side.intensity), 0.5, 1e-12);
  const Mat4 half = glm::rotate(sideways, -kPi / 4, Vec3(1, 0, 0));  // nadir 45° below horizontal
  EXPECT_NEAR(luminance(photometricLight("h", -1, half, d, Rgb(1.0), 1.0, "t", "test").intensity), 0.8, 1e-12);
}

TEST(Luminaire, CulledFromReceiversOutsideItsLitCone) {
  // The cosine file's light leaves only downwards (γ ≤ 90°): nothing above the luminaire's
  // horizontal plane is reached; a downlight cut off at 30° misses what lies beyond it.
  std::ostringstream ies;
  ies << "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 4 1 1 2 0 0 0\n1 1 10\n0 30 60 90\n0\n100 50 0 0\n";
  const auto narrow = std::make_shared<const photometry::PhotometricDistribution>(photometry::parseIes(ies.str(), "narrow.ies"));
  EXPECT_DOUBLE_EQ(narrow->maxAngleFromAxisDeg(), 60.0);  // linear from 50 cd at 30° to 0 at 60°
  const PunctualLight light = photometricLight("n", -1, luminaireNode(0.0), narrow, Rgb(1.0), 1.0, "n", "test");
  EXPECT_TRUE(lightConeReaches(light, {0, 0, 0}, 0.1));
  EXPECT_TRUE(lightConeReaches(light, {5, 0, 0}, 0.1));  // 59° from nadir
  EXPECT_FALSE(lightConeReaches(light, {6, 0, 0}, 0.1));  // 63°
  EXPECT_FALSE(lightConeReaches(light, {0, 6, 0}, 1.0));  // above it
  EXPECT_TRUE(lightConeReaches(light, {6, 0, 0}, 2.0));   // a big receiver straddles the cone
  // A floor tile beyond the cone gets nothing, one under it what the law says.
  Scene scene;
  const uint32_t black = addMaterial(scene, 0.0);
  addQuad(scene, {-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, black);
  addQuad(scene, {7, 0, -1}, {7, 0, 1}, {9, 0, 1}, {9, 0, -1}, black);
  scene.lights.push_back(light);
  const auto s = solve(std::move(scene));
  Vec3 corners[2];
  EXPECT_EQ(luminance(s->leafAt({8, 0, 0}, corners)->irradiance), 0.0);
  EXPECT_NEAR(s->luxAt({0, 0, 0}, {0, 1, 0}) / (100.0 / 9.0), 1.0, 1e-6);
}

// 400 narrow luminaires (lit cone 20°) 3 m over 400 separate floor tiles: culling evaluates
// each luminaire only on the tiles near its cone, not on all 400, and a floor point still gets
// the sum the law gives over every luminaire.
TEST(Luminaire, FourHundredLuminairesCostWhatTheyLight) {
  std::ostringstream ies;
  ies << "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3 1 1 2 0 0 0\n1 1 10\n0 10 20\n0\n1000 500 0\n";
  const auto narrow = std::make_shared<const photometry::PhotometricDistribution>(photometry::parseIes(ies.str(), "narrow.ies"));
  const test::ReferenceTable table = test::referenceTable(narrow->data());
  Scene scene;
  const uint32_t black = addMaterial(scene, 0.0);
  std::vector<Vec3> lights;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) {
      const double x = i - 10.0, z = j - 10.0;  // 0.9 m tiles with 0.1 m gaps: no merging
      addQuad(scene, {x, 0, z}, {x, 0, z + 0.9}, {x + 0.9, 0, z + 0.9}, {x + 0.9, 0, z}, black);
      Mat4 node = glm::translate(Mat4(1.0), Vec3(x + 0.45, 3.0, z + 0.45));
      scene.lights.push_back(photometricLight("l", -1, glm::rotate(node, -kPi / 2, Vec3(1, 0, 0)), narrow, Rgb(1.0),
                                              1.0, "narrow", "test"));
      lights.push_back(Vec3(x + 0.45, 3.0, z + 0.45));
    }
  SolveStats stats;
  const auto s = solve(std::move(scene), &stats);
  // The cone reaches 3 tan 20° = 1.09 m from a luminaire's foot; a tile is bounded by the
  // sphere through its corners (radius 0.64 m), so at most the 3 × 3 tiles around the foot
  // pass (3,364 pairs of 160,000 here).
  EXPECT_LE(stats.direct_light_pairs, 9u * 400u);
  EXPECT_GE(stats.direct_light_pairs, 9u * 324u);  // at least the 3 × 3 lit ones of every inner luminaire
  const Vec3 x(0.2, 0.0, 0.3);
  double expected = 0.0;
  for (const Vec3& l : lights) expected += expectedLux(table, l, x, {1, 0, 0}, {0, 0, -1});
  EXPECT_GT(expected, 0.0);
  EXPECT_NEAR(s->luxAt(x, {0, 1, 0}) / expected, 1.0, 0.02);
  Vec3 corners[2];
  double leaf_expected = 0.0;
  const Element* leaf = s->leafAt(x, corners);
  ASSERT_NE(leaf, nullptr);
  for (const Vec3& l : lights) leaf_expected += expectedLeafLux(table, l, corners, {1, 0, 0}, {0, 0, -1});
  EXPECT_NEAR(luminance(leaf->irradiance) / leaf_expected, 1.0, 0.02);
}

// The sun at 30° elevation (E_n = 1000 lx) beside a black 1 m box: E_n sin 30° on the open
// floor, nothing in the box's shadow, which reaches 1/tan 30° = 1.732 m behind it.
TEST(Daylight, SunAt30DegreesLightsTheFloorAndTheBoxShadowsIt) {
  Scene scene = blackFloor();
  const uint32_t black = addMaterial(scene, 0.0);
  const Vec3 lo(0, 0, 0), hi(1, 1, 1);
  addQuad(scene, {0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}, black);  // top, +y
  addQuad(scene, {0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}, black);  // x = 0, −x
  addQuad(scene, {1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}, black);  // x = 1, +x
  addQuad(scene, {0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}, black);  // z = 0, −z
  addQuad(scene, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, black);  // z = 1, +z
  PunctualLight sun;
  sun.type = LightType::directional;
  sun.direction = glm::normalize(Vec3(std::cos(kPi / 6), -std::sin(kPi / 6), 0.0));
  sun.intensity = Rgb(1000.0);
  scene.lights.push_back(sun);
  const auto s = solve(std::move(scene));
  for (const Vec3 lit : {Vec3(-1, 0, 0.5), Vec3(3.5, 0, 0.5), Vec3(1.5, 0, 2), Vec3(-4, 0, -4)}) {
    EXPECT_NEAR(s->luxAt(lit, {0, 1, 0}) / 500.0, 1.0, 0.01) << lit.x << "," << lit.z;
    Vec3 corners[2];
    EXPECT_NEAR(luminance(s->leafAt(lit, corners)->irradiance) / 500.0, 1.0, 0.01) << lit.x << "," << lit.z;
  }
  for (const Vec3 dark : {Vec3(1.3, 0, 0.5), Vec3(2.2, 0, 0.5), Vec3(1.8, 0, 0.3)}) {
    EXPECT_EQ(s->luxAt(dark, {0, 1, 0}), 0.0) << dark.x << "," << dark.z;
    Vec3 corners[2];
    EXPECT_LT(luminance(s->leafAt(dark, corners)->irradiance), 5.0) << dark.x << "," << dark.z;  // 1% of 500
  }
  // The box's sunlit side: E_n cos 0° on x = 0, facing −x straight into the sun's horizontal part.
  EXPECT_NEAR(s->luxAt({-1e-4, 0.5, 0.5}, {-1, 0, 0}) / (1000.0 * std::cos(kPi / 6)), 1.0, 0.01);
}

TEST(Daylight, OpenHorizontalPointUnderTheOvercastSkyReceivesSevenNinthsPiLz) {
  Scene scene = blackFloor(50.0);
  scene.sky = overcastSky(10000.0);
  const double lz = scene.sky->zenith_luminance;
  EXPECT_NEAR(lz, 9.0 * 10000.0 / (7.0 * kPi), 1e-9);
  const auto s = solve(std::move(scene));
  const double expected = 7.0 / 9.0 * kPi * lz;
  for (const Vec3 x : {Vec3(0, 0, 0), Vec3(12, 0, -7)}) {
    EXPECT_NEAR(s->luxAt(x, {0, 1, 0}) / expected, 1.0, 0.01);
    Vec3 corners[2];
    EXPECT_NEAR(luminance(s->leafAt(x, corners)->irradiance) / expected, 1.0, 0.01);
  }
  // A vertical surface sees half the sky dome, brighter near the zenith than the horizon:
  // E_v = L_z/3 ∫∫ (1 + 2 sin θ) cos θ cos φ · cos θ dθ dφ over the facing quarter sphere
  //     = L_z/3 (π/2 + 4/3) (elevation θ, azimuth φ from the normal), here integrated in closed form.
  const double vertical = lz / 3.0 * (kPi / 2.0 + 4.0 / 3.0);
  EXPECT_NEAR(luminance(irradianceAtPoint(s->scene, s->polygons, s->solver->solution(), *s->vis, {0, 1, 0}, {1, 0, 0})) /
                  vertical, 1.0, 0.02);
}

// Daylight enters through an opening: a closed black box 4 × 1 × 4 m whose ceiling has a
// 2 × 2 m hole; under the hole's centre E = ∫ L(dir) cos² θ / r² dA over the hole (θ from the
// vertical, both planes horizontal), integrated here on a 200 × 200 grid.
TEST(Daylight, SkyLightEntersThroughAnOpening) {
  Scene scene;
  const uint32_t black = addMaterial(scene, 0.0);
  addQuad(scene, {-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2}, black);  // floor, +y
  for (const auto& q : std::vector<std::array<Vec3, 4>>{
           {Vec3(-2, 0, -2), Vec3(2, 0, -2), Vec3(2, 1, -2), Vec3(-2, 1, -2)},   // z = −2, +z
           {Vec3(-2, 0, 2), Vec3(-2, 1, 2), Vec3(2, 1, 2), Vec3(2, 0, 2)},       // z = 2, −z
           {Vec3(-2, 0, -2), Vec3(-2, 1, -2), Vec3(-2, 1, 2), Vec3(-2, 0, 2)},   // x = −2, +x
           {Vec3(2, 0, -2), Vec3(2, 0, 2), Vec3(2, 1, 2), Vec3(2, 1, -2)}})      // x = 2, −x
    addQuad(scene, q[0], q[1], q[2], q[3], black);
  // Ceiling at y = 1 facing down, a frame of four quads around the hole |x|, |z| < 1.
  addQuad(scene, {-2, 1, -2}, {2, 1, -2}, {2, 1, -1}, {-2, 1, -1}, black);
  addQuad(scene, {-2, 1, 1}, {2, 1, 1}, {2, 1, 2}, {-2, 1, 2}, black);
  addQuad(scene, {-2, 1, -1}, {-1, 1, -1}, {-1, 1, 1}, {-2, 1, 1}, black);
  addQuad(scene, {1, 1, -1}, {2, 1, -1}, {2, 1, 1}, {1, 1, 1}, black);
  scene.sky = overcastSky(10000.0);
  const OvercastSky sky = *scene.sky;
  const auto s = solve(std::move(scene));
  // The query at a finer stratification: the hole is a quarter of the hemisphere's cells.
  s->scene.sky->samples_per_axis = 64;
  double expected = 0.0;
  const int n = 200;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vec3 d(-1.0 + 2.0 * (i + 0.5) / n, 1.0, -1.0 + 2.0 * (j + 0.5) / n);
      const double r2 = glm::dot(d, d), cos_t = 1.0 / std::sqrt(r2);
      expected += sky.zenith_luminance * (1.0 + 2.0 * cos_t) / 3.0 * cos_t * cos_t / r2 * (4.0 / (n * n));
    }
  EXPECT_NEAR(s->luxAt({0, 0, 0}, {0, 1, 0}) / expected, 1.0, 0.02);
  EXPECT_LT(expected, 0.7 * sky.horizontalIlluminance());  // the box does block part of the sky (64% gets in)
  EXPECT_EQ(s->luxAt({-1.9, 0.999, 0}, {0, -1, 0}), 0.0);  // the ceiling's underside sees no sky
}

}  // namespace
}  // namespace rad
