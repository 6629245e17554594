// The CIE 171:2006 analytical test cases a diffuse simulator can run (the cases with glazing are
// left out: this program has no transmitting materials). Each reference is derived here from the
// case's closed form (the inverse-square law, the corner formula and rectangle algebra, the
// integrating sphere, the CIE overcast sky's luminance integrated over an opening with an exact
// ray test against the masks), never from the program. Each point prints a row of the table in
// docs/validation.md: case, point, reference, ours, error, criterion.
#include "engine/scene/luminaire.h"
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solved_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

namespace rad {
namespace {

using test::addMaterial;
using test::addQuad;
using test::cornerFormFactor;

constexpr double kPi = std::numbers::pi;

// One compared point: prints its table row and checks it against the case's criterion.
void expectCase(const std::string& tc, const std::string& point, double reference, double ours, double criterion) {
  const double error = reference != 0.0 ? ours / reference - 1.0 : ours;
  std::printf("[ CIE 171 %s ] %-28s reference %10.4f  ours %10.4f  error %+6.2f%%  criterion %.0f%%\n", tc.c_str(),
              point.c_str(), reference, ours, 100.0 * error, 100.0 * criterion);
  EXPECT_LE(std::abs(error), criterion) << tc << " " << point << ": reference " << reference << ", ours " << ours;
}

// A box's six faces facing in, without the ones `open` names (0 floor, 1 ceiling, 2 z = lo,
// 3 z = hi, 4 x = lo, 5 x = hi).
void addRoom(Scene& scene, const Vec3& lo, const Vec3& hi, uint32_t material, std::vector<int> open = {}) {
  const Vec3 p000(lo.x, lo.y, lo.z), p100(hi.x, lo.y, lo.z), p010(lo.x, hi.y, lo.z), p110(hi.x, hi.y, lo.z),
      p001(lo.x, lo.y, hi.z), p101(hi.x, lo.y, hi.z), p011(lo.x, hi.y, hi.z), p111(hi.x, hi.y, hi.z);
  const std::array<std::array<Vec3, 4>, 6> faces = {{{p000, p001, p101, p100},
                                                     {p010, p110, p111, p011},
                                                     {p000, p100, p110, p010},
                                                     {p001, p011, p111, p101},
                                                     {p000, p010, p011, p001},
                                                     {p100, p101, p111, p110}}};
  for (int f = 0; f < 6; ++f)
    if (std::find(open.begin(), open.end(), f) == open.end())
      addQuad(scene, faces[f][0], faces[f][1], faces[f][2], faces[f][3], material);
}

// A horizontal black plate seen from both sides: an obstruction.
void addPlateY(Scene& scene, double y, double x0, double x1, double z0, double z1, uint32_t m) {
  addQuad(scene, {x0, y, z0}, {x0, y, z1}, {x1, y, z1}, {x1, y, z0}, m);
}

// Form factor from a point at height c, facing a parallel plane, to the rectangle
// [x0, x1] × [z0, z1] of that plane, the point's foot at the origin: the corner formula with
// signed corners (rectangle algebra).
double parallelRectangle(double x0, double x1, double z0, double z1, double c) {
  const auto f = [c](double u, double w) {
    const double s = (u < 0 ? -1.0 : 1.0) * (w < 0 ? -1.0 : 1.0);
    return s * cornerFormFactor(std::abs(u), std::abs(w), c);
  };
  if (x1 <= x0 || z1 <= z0) return 0.0;
  return f(x1, z1) - f(x0, z1) - f(x1, z0) + f(x0, z0);
}

struct Rect {
  double x0, x1, z0, z1;
  Rect clip(const Rect& o) const { return {std::max(x0, o.x0), std::min(x1, o.x1), std::max(z0, o.z0), std::min(z1, o.z1)}; }
  Rect shifted(double dx, double dz) const { return {x0 - dx, x1 - dx, z0 - dz, z1 - dz}; }
};

double overcast(double lz, double cos_zenith) { return lz * (1.0 + 2.0 * cos_zenith) / 3.0; }

BakeOptions accurate() {
  BakeOptions o;
  o.residual = 1e-4;
  return o;
}

// ---- 5.2 point sources over a plane ----------------------------------------------------------

// Two isotropic point sources (1000 cd 3 m up, 500 cd 2 m up and 2 m over) above a black floor:
// E = Σ I cos θ / d².
TEST(Cie171, PointSourcesOverAPlane_5_2) {
  Scene scene;
  addQuad(scene, {-20, 0, -20}, {-20, 0, 20}, {20, 0, 20}, {20, 0, -20}, addMaterial(scene, 0.0));
  const std::array<std::pair<Vec3, double>, 2> lamps = {{{{0, 3, 0}, 1000.0}, {{2, 2, 0}, 500.0}}};
  for (const auto& [x, cd] : lamps) scene.lights.push_back(test::pointLight(x, cd));
  const auto s = test::solveScene(std::move(scene), accurate());
  for (const Vec3 p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(4, 0, 0), Vec3(0, 0, 3), Vec3(-3, 0, -3), Vec3(6, 0, 2)}) {
    double e = 0.0;
    for (const auto& [x, cd] : lamps) {
      const Vec3 d = x - p;
      e += cd * d.y / std::pow(glm::dot(d, d), 1.5);
    }
    expectCase("5.2", "(" + std::to_string(int(p.x)) + ", " + std::to_string(int(p.z)) + ")", e, s->luxAt(p, {0, 1, 0}), 0.01);
  }
}

// ---- 5.3 area source ---------------------------------------------------------------------------

// A 1 × 1 m Lambertian emitter (L = 1000 cd/m²) 1.5 m above a black floor: E = πL F, F from
// the corner formula by rectangle algebra (under the centre, under a corner, beside, far out).
TEST(Cie171, AreaSource_5_3) {
  Scene scene;
  const double h = 1.5, lum = 1000.0;
  addQuad(scene, {0, h, 0}, {1, h, 0}, {1, h, 1}, {0, h, 1}, addMaterial(scene, 0.0, lum));  // facing −y
  addQuad(scene, {-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}, addMaterial(scene, 0.0));
  const auto s = test::solveScene(std::move(scene), accurate());
  for (const Vec3 p : {Vec3(0.5, 0, 0.5), Vec3(0, 0, 0), Vec3(1.5, 0, 0.5), Vec3(2.5, 0, -1), Vec3(-3, 0, 4)}) {
    const double e = kPi * lum * parallelRectangle(0 - p.x, 1 - p.x, 0 - p.z, 1 - p.z, h);
    char name[64];
    std::snprintf(name, sizeof name, "(%.1f, %.1f)", p.x, p.z);
    expectCase("5.3", name, e, s->luxAt(p, {0, 1, 0}), 0.01);
  }
}

// ---- 5.4 flux conservation ---------------------------------------------------------------------

// A closed 4 × 3 × 5 m room, a 1000 lm isotropic source off centre: with black walls every
// lumen lands once (Σ E A = Φ); with ρ = 0.5 every lumen is absorbed once (Σ (1 − ρ) E A = Φ).
TEST(Cie171, FluxConservation_5_4) {
  const double flux = 1000.0;
  for (const double rho : {0.0, 0.5}) {
    Scene scene;
    addRoom(scene, {0, 0, 0}, {4, 3, 5}, addMaterial(scene, rho));
    scene.lights.push_back(test::pointLight({1.1, 2.4, 3.7}, flux / (4.0 * kPi)));
    BakeOptions o = accurate();
    o.oracle_tolerance = 2e-3;  // a global balance: the mesh does not change it
    o.passes = 1;
    const auto s = test::solveScene(std::move(scene), o);
    const double area = 2.0 * (4 * 3 + 4 * 5 + 3 * 5);
    const double absorbed = (1.0 - rho) * test::meanLeafLux(s->solver->solution(), s->polygons) * area;
    expectCase("5.4", rho == 0.0 ? "landed, rho 0 (lm)" : "absorbed, rho 0.5 (lm)", flux, absorbed, 0.01);
  }
}

// ---- 5.6 / 5.7 diffuse reflection without and with an obstruction ------------------------------

// A 4 × 4 m floor of ρ = 0.5 in a black open-topped box 3 m deep, lit straight down by a sun of
// 1000 lx: the floor's exitance is ρE everywhere lit, and a point 2.5 m up facing down receives
// E_r = ρE F(point → lit floor it sees). With a black 1 × 1 m plate 1.5 m up (5.7) the plate
// shades its footprint and hides, from the point, the floor behind it (its projection from the
// point); F by rectangle algebra over the floor less both (union by inclusion–exclusion).
struct DiffuseReflection {
  static constexpr double kHalf = 2.0, kDepth = 3.0, kRho = 0.5, kSun = 1000.0, kPointY = 2.5, kPlateY = 1.5;
  static constexpr Rect kFloor{-kHalf, kHalf, -kHalf, kHalf};
  static constexpr Rect kPlate{-0.5, 0.5, -0.5, 0.5};

  static std::unique_ptr<test::SolvedScene> solve(bool obstructed) {
    Scene scene;
    addQuad(scene, {-kHalf, 0, -kHalf}, {-kHalf, 0, kHalf}, {kHalf, 0, kHalf}, {kHalf, 0, -kHalf}, addMaterial(scene, kRho));
    addRoom(scene, {-kHalf, 0, -kHalf}, {kHalf, kDepth, kHalf}, addMaterial(scene, 0.0), {0, 1});
    if (obstructed) addPlateY(scene, kPlateY, kPlate.x0, kPlate.x1, kPlate.z0, kPlate.z1, addMaterial(scene, 0.0, 0.0, true));
    PunctualLight sun;
    sun.type = LightType::directional;
    sun.direction = Vec3(0, -1, 0);
    sun.intensity = Rgb(kSun);
    scene.lights.push_back(sun);
    return test::solveScene(std::move(scene), accurate());
  }

  // ρE × F over the lit floor the point sees.
  static double reference(const Vec3& p, bool obstructed) {
    const double c = p.y;
    const auto f = [&](const Rect& r) {
      const Rect q = r.clip(kFloor).shifted(p.x, p.z);
      return parallelRectangle(q.x0, q.x1, q.z0, q.z1, c);
    };
    double form_factor = f(kFloor);
    if (obstructed) {
      const double k = p.y / (p.y - kPlateY);  // the plate's projection from p onto the floor
      const Rect hidden{p.x + k * (kPlate.x0 - p.x), p.x + k * (kPlate.x1 - p.x), p.z + k * (kPlate.z0 - p.z),
                        p.z + k * (kPlate.z1 - p.z)};
      form_factor -= f(hidden) + f(kPlate) - f(hidden.clip(kPlate));
    }
    return kRho * kSun * form_factor;
  }
};

TEST(Cie171, DiffuseReflectionWithoutObstruction_5_6) {
  const auto s = DiffuseReflection::solve(false);
  expectCase("5.6", "floor, direct", DiffuseReflection::kSun, s->luxAt({0.3, 0, -0.7}, {0, 1, 0}), 0.01);
  for (const Vec3 p : {Vec3(0, 2.5, 0), Vec3(1.0, 2.5, 0.5), Vec3(1.8, 2.5, 1.8), Vec3(-1.5, 1.0, 0.0)}) {
    char name[64];
    std::snprintf(name, sizeof name, "(%.1f, %.1f, %.1f) down", p.x, p.y, p.z);
    expectCase("5.6", name, DiffuseReflection::reference(p, false), s->luxAt(p, {0, -1, 0}), 0.02);
  }
}

TEST(Cie171, DiffuseReflectionWithAnObstruction_5_7) {
  const auto s = DiffuseReflection::solve(true);
  expectCase("5.7", "floor, in the shadow", 0.0, s->luxAt({0.1, 0, 0.2}, {0, 1, 0}), 0.0);
  for (const Vec3 p : {Vec3(0, 2.5, 0), Vec3(0.9, 2.5, 0.3), Vec3(1.6, 2.5, -1.2), Vec3(-1.2, 2.5, 1.5)}) {
    char name[64];
    std::snprintf(name, sizeof name, "(%.1f, %.1f, %.1f) down", p.x, p.y, p.z);
    expectCase("5.7", name, DiffuseReflection::reference(p, true), s->luxAt(p, {0, -1, 0}), 0.02);
  }
}

// ---- 5.8 internal reflected component in a cube ------------------------------------------------

// A 4 m cube of uniform reflectance ρ, a 1000 lm isotropic source at its centre: the direct
// flux lands once (mean Φ/A), and the interreflected part is a geometric series in ρ, so the
// mean internal reflected component is Φρ / (A (1 − ρ)) (the integrating sphere, exact for the
// mean of any closed room of uniform ρ).
TEST(Cie171, InternalReflectedComponentInACube_5_8) {
  const double flux = 1000.0, side = 4.0, area = 6.0 * side * side;
  for (const double rho : {0.0, 0.2, 0.5, 0.8, 0.9, 0.95}) {
    Scene scene;
    addRoom(scene, {0, 0, 0}, {side, side, side}, addMaterial(scene, rho));
    scene.lights.push_back(test::pointLight({side / 2, side / 2, side / 2}, flux / (4.0 * kPi)));
    BakeOptions o;
    // What stays unshot at 1e-3 adds at most 1e-3 / (1 − ρ) of the direct mean: 0.1% of the IRC.
    o.residual = 1e-3;
    o.oracle_tolerance = 2e-3;  // a global balance: the mesh does not change the mean
    o.passes = 1;
    const auto s = test::solveScene(std::move(scene), o);
    ASSERT_TRUE(s->stats.converged);
    const double irc = test::meanLeafLux(s->solver->solution(), s->polygons) - flux / area;
    const double reference = flux * rho / (area * (1.0 - rho));
    char name[64];
    std::snprintf(name, sizeof name, "mean IRC, rho %.2f (lx)", rho);
    if (rho == 0.0) {
      // No reflected light at all: compared with the direct mean.
      std::printf("[ CIE 171 5.8 ] %-28s reference %10.4f  ours %10.4f  (of a direct mean %.4f)\n", name, 0.0, irc, flux / area);
      EXPECT_LT(std::abs(irc), 1e-3 * flux / area);
    } else {
      expectCase("5.8", name, reference, irc, 0.01);
    }
  }
}

// ---- 5.9, 5.11, 5.13, 5.14 sky component through openings ---------------------------------------

// The CIE overcast sky (L = L_z (1 + 2 cos θ)/3, θ from the zenith; 10 klx on the open
// horizontal) through an opening: E = ∫ L(dir) cos θ_point cos θ_opening / r² dA over the
// opening, for the directions that pass every mask, on a 400 × 400 midpoint grid. The rooms
// and masks are black, so what arrives is the sky component (SC = E / E_outside).
constexpr double kSkyLux = 10000.0;

struct Opening {
  Vec3 corner, edge_u, edge_v;  // the opening: corner + s·edge_u + t·edge_v, s, t ∈ [0, 1]
};

double skyThrough(const OvercastSky& sky, const Opening& w, const Vec3& p, const Vec3& n,
                  const std::function<bool(const Vec3&, const Vec3&)>& blocked = {}) {
  const Vec3 normal = glm::normalize(glm::cross(w.edge_u, w.edge_v));
  const double area = glm::length(glm::cross(w.edge_u, w.edge_v));
  const int k = 400;
  double e = 0.0;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      const Vec3 x = w.corner + (i + 0.5) / k * w.edge_u + (j + 0.5) / k * w.edge_v;
      const Vec3 d = x - p;
      const double r2 = glm::dot(d, d), r = std::sqrt(r2);
      const double cos_p = glm::dot(n, d) / r, cos_w = std::abs(glm::dot(normal, d)) / r, cos_z = d.y / r;
      if (cos_p <= 0.0 || cos_z <= 0.0) continue;
      if (blocked && blocked(x, d / r)) continue;
      e += overcast(sky.zenith_luminance, cos_z) * cos_p * cos_w / r2 * area / (k * k);
    }
  return e;
}

std::unique_ptr<test::SolvedScene> solveSky(Scene scene) {
  scene.sky = overcastSky(kSkyLux);
  auto s = test::solveScene(std::move(scene), accurate());
  s->scene.sky->samples_per_axis = 512;  // the query's directions: an opening is a small share of them
  return s;
}

void expectSky(const std::string& tc, const test::SolvedScene& s, const Opening& w, const Vec3& p, const Vec3& n,
               const std::function<bool(const Vec3&, const Vec3&)>& blocked = {}) {
  const double reference = skyThrough(*s.scene.sky, w, p, n, blocked) / kSkyLux * 100.0;
  char name[64];
  std::snprintf(name, sizeof name, "SC %% at (%.1f, %.1f, %.1f)", p.x, p.y, p.z);
  expectCase(tc, name, reference, s.luxAt(p, n) / kSkyLux * 100.0, 0.02);
}

// 5.9: a black room 4 × 4 m, 3 m high, a 2 × 1 m opening in its roof; points on the floor.
TEST(Cie171, SkyComponentThroughARoofOpening_5_9) {
  Scene scene;
  const uint32_t black = addMaterial(scene, 0.0);
  addRoom(scene, {0, 0, 0}, {4, 3, 4}, black, {1});
  // The ceiling around the opening x ∈ [1, 3], z ∈ [1.5, 2.5], facing down.
  const auto ceiling = [&](double x0, double x1, double z0, double z1) {
    addQuad(scene, {x0, 3, z0}, {x1, 3, z0}, {x1, 3, z1}, {x0, 3, z1}, black);
  };
  ceiling(0, 4, 0, 1.5);
  ceiling(0, 4, 2.5, 4);
  ceiling(0, 1, 1.5, 2.5);
  ceiling(3, 4, 1.5, 2.5);
  const auto s = solveSky(std::move(scene));
  const Opening roof{{1, 3, 1.5}, {2, 0, 0}, {0, 0, 1}};
  for (const Vec3 p : {Vec3(2, 0, 2), Vec3(1, 0, 2), Vec3(0.5, 0, 0.5), Vec3(3.5, 0, 3)}) expectSky("5.9", *s, roof, p, {0, 1, 0});
}

// The façade room of 5.11, 5.13 and 5.14: black, 4 m deep (x), 4 m wide (z), 3 m high, a 2 m wide,
// 1.5 m high window in the façade x = 0 from 1 m up.
constexpr double kSill = 1.0, kHead = 2.5, kJamb0 = 1.0, kJamb1 = 3.0;

Scene facadeRoom(uint32_t& black) {
  Scene scene;
  black = addMaterial(scene, 0.0, 0.0, true);
  addRoom(scene, {0, 0, 0}, {4, 3, 4}, black, {4});
  // The façade x = 0 facing +x, around the window.
  const auto wall = [&](double z0, double z1, double y0, double y1) {
    addQuad(scene, {0, y0, z0}, {0, y1, z0}, {0, y1, z1}, {0, y0, z1}, black);
  };
  wall(0, 4, 0, kSill);
  wall(0, 4, kHead, 3);
  wall(0, kJamb0, kSill, kHead);
  wall(kJamb1, 4, kSill, kHead);
  return scene;
}

const Opening kWindow{{0, kSill, kJamb0}, {0, 0, kJamb1 - kJamb0}, {0, kHead - kSill, 0}};
const std::array<std::pair<Vec3, Vec3>, 4> kFacadePoints = {{{{1, 0, 2}, {0, 1, 0}},
                                                             {{2.5, 0, 1}, {0, 1, 0}},
                                                             {{1, 0.8, 3.5}, {0, 1, 0}},
                                                             {{4, 1.5, 2}, {-1, 0, 0}}}};

// 5.11: the sky through the bare window.
TEST(Cie171, SkyComponentThroughAFacadeOpening_5_11) {
  uint32_t black = 0;
  const auto s = solveSky(facadeRoom(black));
  for (const auto& [p, n] : kFacadePoints) expectSky("5.11", *s, kWindow, p, n);
}

// 5.13: a horizontal mask, a facing obstruction 6 m high, 40 m long, 10 m out from the façade
// (it hides the sky below about 27° elevation from the window's middle); the reference drops
// each direction that meets its plane x = −10 below its top.
TEST(Cie171, SkyComponentWithAHorizontalMask_5_13) {
  uint32_t black = 0;
  Scene scene = facadeRoom(black);
  const double x = -10.0, top = 6.0, half = 20.0;
  addQuad(scene, {x, 0, 2 - half}, {x, top, 2 - half}, {x, top, 2 + half}, {x, 0, 2 + half}, black);
  const auto s = solveSky(std::move(scene));
  const auto blocked = [&](const Vec3& at, const Vec3& d) {
    const double t = (x - at.x) / d.x;  // d.x < 0: out through the façade
    const Vec3 q = at + t * d;
    return t > 0.0 && q.y < top && std::abs(q.z - 2.0) < half;
  };
  for (const auto& [p, n] : kFacadePoints) expectSky("5.13", *s, kWindow, p, n, blocked);
}

// 5.14: a vertical mask, a fin 2 m deep standing out of the façade beside the window's jamb
// z = 3, from the ground to 6 m: it hides the sky towards +z.
TEST(Cie171, SkyComponentWithAVerticalMask_5_14) {
  uint32_t black = 0;
  Scene scene = facadeRoom(black);
  const double z = kJamb1, depth = 2.0, top = 6.0;
  addQuad(scene, {0, 0, z}, {-depth, 0, z}, {-depth, top, z}, {0, top, z}, black);
  const auto s = solveSky(std::move(scene));
  const auto blocked = [&](const Vec3& at, const Vec3& d) {
    if (d.z <= 0.0) return false;
    const double t = (z - at.z) / d.z;
    const Vec3 q = at + t * d;
    return t > 0.0 && q.x > -depth && q.x < 0.0 && q.y < top;
  };
  for (const auto& [p, n] : kFacadePoints) expectSky("5.14", *s, kWindow, p, n, blocked);
}

}  // namespace
}  // namespace rad
