// Energy in open scenes, where no closure forces the balance: a shot's raw form-factor sum
// against the analytic sum of an open box, an L-shaped room with a window, lit round its corner,
// and a furnished room, against a photon tracer written here over the same polygons (not the
// code under test).
#include "engine/solver/solver.h"

#include "tests/engine/energy_checks.h"
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solved_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace rad {
namespace {

using test::addMaterial;
using test::addQuad;

constexpr double kPi = std::numbers::pi;

// Howell C-11: directly opposed parallel rectangles a × b at distance c.
double parallelRectangles(double a, double b, double c) {
  const double x = a / c, y = b / c, x1 = 1.0 + x * x, y1 = 1.0 + y * y;
  return 2.0 / (kPi * x * y) *
         (std::log(std::sqrt(x1 * y1 / (x1 + y * y))) + x * std::sqrt(y1) * std::atan(x / std::sqrt(y1)) +
          y * std::sqrt(x1) * std::atan(y / std::sqrt(x1)) - x * std::atan(x) - y * std::atan(y));
}

std::string solverName(const ::testing::TestParamInfo<SolverKind>& info) {
  return info.param == SolverKind::gathering ? "gathering" : "shooting";
}

class OpenScene : public ::testing::TestWithParam<SolverKind> {
 protected:
  BakeOptions options() const {
    BakeOptions o;
    o.solver = GetParam();
    o.residual = 1e-4;
    o.passes = 1;  // the first shot's sum does not wait for the mesh to settle
    return o;
  }
};

// A 1 m cube without its ceiling, its floor emitting uniformly: the floor's first shot sends
// 1 − F(floor → opening) of its light to the walls, and the rest leaves. Nothing rescales an
// open shot, so the raw sum is what the kernels integrate to.
TEST_P(OpenScene, OpenBoxFloorSendsOneMinusTheOpeningsFormFactor) {
  Scene scene;
  const uint32_t emitter = addMaterial(scene, 0.0, 100.0);
  const uint32_t wall = addMaterial(scene, 0.5);
  const Vec3 p000(0, 0, 0), p100(1, 0, 0), p010(0, 1, 0), p110(1, 1, 0), p001(0, 0, 1), p101(1, 0, 1),
      p011(0, 1, 1), p111(1, 1, 1);
  addQuad(scene, p000, p001, p101, p100, emitter);  // floor, +y
  addQuad(scene, p000, p100, p110, p010, wall);     // z = 0, +z
  addQuad(scene, p001, p011, p111, p101, wall);     // z = 1, −z
  addQuad(scene, p000, p010, p011, p001, wall);     // x = 0, +x
  addQuad(scene, p100, p101, p111, p110, wall);     // x = 1, −x
  const auto s = test::solveScene(std::move(scene), options());
  ASSERT_TRUE(s->stats.converged);
  const Solution& sol = s->solver->solution();
  uint32_t floor = 0;
  while (floor < sol.surfaces.size() && s->polygons[sol.surfaces[floor].polygon].material != emitter) ++floor;
  ASSERT_LT(floor, sol.surfaces.size());
  const double expected = 1.0 - parallelRectangles(1.0, 1.0, 1.0);  // 0.80018
  const double raw = test::firstShotSum(s->stats, floor);
  std::printf("[ open box ] floor's raw form-factor sum %.5f, analytic %.5f\n", raw, expected);
  EXPECT_NEAR(raw / expected, 1.0, 0.01);
  EXPECT_EQ(s->stats.enclosed_shots, 0u);
  EXPECT_EQ(s->stats.closed_shots, 0u);
  EXPECT_LT(s->stats.max_raw_form_factor_sum, 0.99);  // every shot loses light through the top
}

// ---- the L-shaped room ---------------------------------------------------------------------------

// A quad of the scene, counter-clockwise seen from its front, and the group it tallies into.
struct Quad {
  std::array<Vec3, 4> p;
  int group = 0;
};

// Floor plan: wing A = [0,6] × [0,3] (x, z), wing B = [0,3] × [3,6], 3 m high; a window 1 × 1.2 m
// in wing A's end wall x = 6. Floors ρ 0.5, walls 0.7, ceilings 0.8, each wing its own group.
enum Group { floor_a, floor_b, walls_a, walls_b, ceiling_a, ceiling_b, kGroups };
constexpr std::array<double, kGroups> kReflectance = {0.5, 0.5, 0.7, 0.7, 0.8, 0.8};
constexpr std::array<const char*, kGroups> kGroupName = {"floor A", "floor B", "walls A", "walls B", "ceiling A", "ceiling B"};
constexpr double kHeight = 3.0;
const Vec3 kLamp(1.5, 2.5, 4.5);  // in wing B: no straight line from it leaves by the window
constexpr double kLampFlux = 1000.0;

// Axis-aligned wall pieces facing +x/−x (at x) or +z/−z (at z).
Quad wallX(double x, double z0, double z1, double y0, double y1, bool facing_plus, int g) {
  if (facing_plus) return {{Vec3(x, y0, z0), Vec3(x, y1, z0), Vec3(x, y1, z1), Vec3(x, y0, z1)}, g};
  return {{Vec3(x, y0, z0), Vec3(x, y0, z1), Vec3(x, y1, z1), Vec3(x, y1, z0)}, g};
}
Quad wallZ(double z, double x0, double x1, double y0, double y1, bool facing_plus, int g) {
  if (facing_plus) return {{Vec3(x0, y0, z), Vec3(x1, y0, z), Vec3(x1, y1, z), Vec3(x0, y1, z)}, g};
  return {{Vec3(x0, y0, z), Vec3(x0, y1, z), Vec3(x1, y1, z), Vec3(x1, y0, z)}, g};
}
Quad floorQuad(double x0, double x1, double z0, double z1, int g) {
  return {{Vec3(x0, 0, z0), Vec3(x0, 0, z1), Vec3(x1, 0, z1), Vec3(x1, 0, z0)}, g};
}
Quad ceilingQuad(double x0, double x1, double z0, double z1, int g) {
  return {{Vec3(x0, kHeight, z0), Vec3(x1, kHeight, z0), Vec3(x1, kHeight, z1), Vec3(x0, kHeight, z1)}, g};
}

std::vector<Quad> lShapedRoom() {
  const double h = kHeight;
  return {
      floorQuad(0, 6, 0, 3, floor_a), floorQuad(0, 3, 3, 6, floor_b),
      ceilingQuad(0, 6, 0, 3, ceiling_a), ceilingQuad(0, 3, 3, 6, ceiling_b),
      wallZ(0, 0, 6, 0, h, true, walls_a),                  // z = 0
      wallZ(3, 3, 6, 0, h, false, walls_a),                 // z = 3 (the inner corner's A side)
      wallX(0, 0, 3, 0, h, true, walls_a),                  // x = 0, wing A
      wallX(6, 0, 3, 0, 1, false, walls_a),                 // x = 6 under the window
      wallX(6, 0, 3, 2.2, h, false, walls_a),               // above it
      wallX(6, 0, 1, 1, 2.2, false, walls_a),               // beside it
      wallX(6, 2, 3, 1, 2.2, false, walls_a),
      wallX(0, 3, 6, 0, h, true, walls_b),                  // x = 0, wing B
      wallX(3, 3, 6, 0, h, false, walls_b),                 // x = 3 (the inner corner's B side)
      wallZ(6, 0, 3, 0, h, false, walls_b),                 // z = 6
  };
}

Vec3 quadNormal(const Quad& q) { return glm::normalize(glm::cross(q.p[1] - q.p[0], q.p[2] - q.p[0])); }

// The photon tracer: photons leave the lamp isotropically, each hit tallies its flux into the
// surface's group, and it goes on (Russian roulette with the reflectance) in a cosine-weighted
// direction. A photon that hits nothing has left by the window; one that hits a quad's back is
// absorbed there (the product's single-sided back blocks light and receives none).
struct PhotonTally {
  std::vector<double> incident_lm;
  double escaped_lm = 0.0;
  double on_backs_lm = 0.0;
};

class PhotonTracer {
 public:
  PhotonTracer(std::vector<Quad> quads, std::vector<double> reflectance, const Vec3& lamp, double lamp_flux)
      : quads_(std::move(quads)), reflectance_(std::move(reflectance)), lamp_(lamp), lamp_flux_(lamp_flux) {
    for (const Quad& q : quads_) normals_.push_back(quadNormal(q));
  }

  PhotonTally trace(size_t photons, uint64_t seed) const {
    std::mt19937_64 rng(seed);
    const auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
    const double w = lamp_flux_ / static_cast<double>(photons);
    PhotonTally tally;
    tally.incident_lm.assign(reflectance_.size(), 0.0);
    for (size_t k = 0; k < photons; ++k) {
      const double cz = 1.0 - 2.0 * uniform(), phi = 2.0 * kPi * uniform(), sz = std::sqrt(1.0 - cz * cz);
      Vec3 o = lamp_, d(sz * std::cos(phi), sz * std::sin(phi), cz);
      while (true) {
        double t = 0.0;
        bool back = false;
        const int hit = nearest(o, d, t, back);
        if (hit < 0) {
          tally.escaped_lm += w;
          break;
        }
        if (back) {
          tally.on_backs_lm += w;
          break;
        }
        const int g = quads_[hit].group;
        tally.incident_lm[g] += w;
        if (uniform() >= reflectance_[g]) break;
        const Vec3& n = normals_[hit];
        o += t * d + 1e-9 * n;
        d = cosineDirection(n, uniform(), uniform());
      }
    }
    return tally;
  }

 private:
  int nearest(const Vec3& o, const Vec3& d, double& t_hit, bool& back) const {
    int best = -1;
    t_hit = 1e300;
    for (size_t i = 0; i < quads_.size(); ++i) {
      const Vec3& n = normals_[i];
      const double dn = glm::dot(n, d);
      if (dn == 0.0) continue;
      const double t = glm::dot(n, quads_[i].p[0] - o) / dn;
      if (t <= 1e-9 || t >= t_hit) continue;
      const Vec3 x = o + t * d;
      bool inside = true;
      for (int e = 0; e < 4 && inside; ++e) {
        const Vec3& a = quads_[i].p[e];
        const Vec3& b = quads_[i].p[(e + 1) % 4];
        inside = glm::dot(glm::cross(b - a, x - a), n) >= 0.0;
      }
      if (inside) {
        t_hit = t;
        best = static_cast<int>(i);
        back = dn > 0.0;
      }
    }
    return best;
  }

  static Vec3 cosineDirection(const Vec3& n, double u, double v) {
    const Vec3 a = std::abs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    const Vec3 t = glm::normalize(glm::cross(n, a));
    const Vec3 b = glm::cross(n, t);
    const double r = std::sqrt(u), phi = 2.0 * kPi * v;
    return glm::normalize(r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(1.0 - u) * n);
  }

  std::vector<Quad> quads_;
  std::vector<double> reflectance_;  // per group
  Vec3 lamp_;
  double lamp_flux_;
  std::vector<Vec3> normals_;
};

// Several bounces carry the light round the corner and out of the window; nothing closes a shot
// (a wrong kernel scale moves every figure here). Each group's incident flux, and the flux that
// leaves, against 2 million photons (standard error under 0.2% on the dimmest group). Five of the
// six groups agree within 0.5%; wing B's floor, under the lamp, reads 2.5% low.
// Shooting only: the gathering solver builds a source's links from the radiosity it has when
// they are built, and a surface the lamp does not reach has none then (docs/limitations.md).
// A scene of quads solved: each group's incident flux (lm), and the flux that leaves or falls on
// a back (the lamp's less what the groups absorb).
struct GroupFluxes {
  std::vector<double> incident;
  double escaped = 0.0;
  SolveStats stats;
};

GroupFluxes solveQuads(const std::vector<Quad>& quads, const std::vector<double>& reflectance, const Vec3& lamp,
                       double lamp_flux, const BakeOptions& o) {
  Scene scene;
  std::vector<uint32_t> material;
  for (double rho : reflectance) material.push_back(addMaterial(scene, rho));
  for (const Quad& q : quads) addQuad(scene, q.p[0], q.p[1], q.p[2], q.p[3], material[q.group]);
  scene.lights.push_back(test::pointLight(lamp, lamp_flux / (4.0 * kPi)));
  const auto s = test::solveScene(std::move(scene), o);
  GroupFluxes out;
  out.incident.assign(reflectance.size(), 0.0);
  out.stats = s->stats;
  const Solution& sol = s->solver->solution();
  for (uint32_t i = 0; i < sol.surfaces.size(); ++i) {
    const Polygon& p = s->polygons[sol.surfaces[i].polygon];
    const auto g = static_cast<size_t>(std::find(material.begin(), material.end(), p.material) - material.begin());
    EXPECT_LT(g, reflectance.size());
    for (const Element& e : sol.hierarchy(i)->elements)
      if (e.isLeaf() && g < reflectance.size())
        out.incident[g] += elementArea(p.frame, e) * e.coverage * luminance(e.irradiance);
  }
  double absorbed = 0.0;
  for (size_t g = 0; g < reflectance.size(); ++g) absorbed += (1.0 - reflectance[g]) * out.incident[g];
  out.escaped = lamp_flux - absorbed;
  return out;
}

GroupFluxes solveLRoom(double residual, UnshotLight unshot) {
  BakeOptions o;
  o.residual = residual;
  o.oracle_tolerance = 1e-3;
  o.passes = 2;
  o.unshot_light = unshot;
  return solveQuads(lShapedRoom(), {kReflectance.begin(), kReflectance.end()}, kLamp, kLampFlux, o);
}

const PhotonTally& lRoomPhotons() {
  static const PhotonTally tally =
      PhotonTracer(lShapedRoom(), {kReflectance.begin(), kReflectance.end()}, kLamp, kLampFlux).trace(2'000'000, 20261223);
  return tally;
}

TEST(OpenLShapedRoom, WithAWindowMatchesAPhotonTracer) {
  const GroupFluxes s = solveLRoom(1e-4, UnshotLight::ambient);
  ASSERT_TRUE(s.stats.converged);
  // Shooters that cannot see the window (wing B's side of the corner) are enclosed and closed;
  // the others lose light through it.
  EXPECT_LT(s.stats.max_raw_form_factor_sum, 1.01);
  EXPECT_LT(s.stats.max_closure_deficit, 0.01);
  const auto& solved = s.incident;
  const double solved_escaped = s.escaped;

  const PhotonTally& mc = lRoomPhotons();
  for (int g = 0; g < kGroups; ++g) {
    std::printf("[ L room ] %-9s incident %8.2f lm, photon tracer %8.2f lm (%+.2f%%)\n", kGroupName[g], solved[g],
                mc.incident_lm[g],
                100.0 * (solved[g] / mc.incident_lm[g] - 1.0));
    EXPECT_NEAR(solved[g] / mc.incident_lm[g], 1.0, 0.03) << kGroupName[g];
  }
  std::printf("[ L room ] out of the window %.2f lm, photon tracer %.2f lm\n", solved_escaped, mc.escaped_lm);
  // The window is 1.2 m² of 99 m² and sees no direct light: under 1% of the lamp's flux leaves,
  // so the balance is compared in lumens, within 0.5% of the lamp's flux.
  EXPECT_GT(mc.escaped_lm, 0.0);
  EXPECT_NEAR(solved_escaped, mc.escaped_lm, 5e-3 * kLampFlux);
}

// Stopped at a residual of 5%, a twentieth of the light the direct pass injected is still
// unshot. Left out, the interreflected light reads low by about that; its ambient estimate
// (solver/unshot_light.h) puts its further bounces back where the interreflection went, which
// in an open room is an extrapolation: against the same photon tracer as above. Measured: the
// worst group (ceiling A) −7.5% left out, −3.2% with the estimate (−1.8% to +1.0% on the
// others); the light out of the window 46.2 lm left out, 11.2 with it, 8.6 traced. (Before the
// link rays grew with a shooter's flux, which keeps more of the light: −6.8% and −2.6%.)
TEST(OpenLShapedRoom, StoppedAtFivePercentTheAmbientTermRestoresTheUnshotLight) {
  const PhotonTally& mc = lRoomPhotons();
  const GroupFluxes ignored = solveLRoom(0.05, UnshotLight::ignored);
  const GroupFluxes ambient = solveLRoom(0.05, UnshotLight::ambient);
  ASSERT_TRUE(ambient.stats.ambient_applied);
  EXPECT_FALSE(ignored.stats.ambient_applied);
  EXPECT_GT(ambient.stats.ambient_flux_lm, 0.0);
  double worst_ignored = 0.0, worst_ambient = 0.0;
  for (int g = 0; g < kGroups; ++g) {
    const double e_ignored = ignored.incident[g] / mc.incident_lm[g] - 1.0;
    const double e_ambient = ambient.incident[g] / mc.incident_lm[g] - 1.0;
    std::printf("[ L room ] %-9s at residual 0.05: ignored %+.2f%%, ambient %+.2f%%\n", kGroupName[g], 100.0 * e_ignored,
                100.0 * e_ambient);
    worst_ignored = std::max(worst_ignored, std::abs(e_ignored));
    worst_ambient = std::max(worst_ambient, std::abs(e_ambient));
  }
  std::printf("[ L room ] out of the window: ignored %.2f lm, ambient %.2f lm, photon tracer %.2f lm\n",
              ignored.escaped, ambient.escaped, mc.escaped_lm);
  EXPECT_GT(worst_ignored, 0.05);
  EXPECT_LT(worst_ambient, 0.035);
  EXPECT_NEAR(ambient.escaped, mc.escaped_lm, 5e-3 * kLampFlux);
  EXPECT_GT(std::abs(ignored.escaped - mc.escaped_lm), 5e-3 * kLampFlux);
}

// ---- a furnished room ---------------------------------------------------------------------------

// A closed room 6 × 6 × 3 m, a lamp 1.5 m under its ceiling's centre. Four black plates 1 m square
// hang 0.2 m under the ceiling, each centred under one of its four root visibility samples (the
// 2-point Gauss nodes, 0.211 and 0.789 of its side, as a classroom's luminaires lie), and 100 seats
// 0.1 m square stand 0.45 m above the floor, their undersides backs.
enum RoomGroup { room_floor, room_walls, room_ceiling, room_plates, room_seats, kRoomGroups };
const std::vector<double> kRoomReflectance = {0.5, 0.7, 0.8, 0.0, 0.5};
constexpr std::array<const char*, kRoomGroups> kRoomGroupName = {"floor", "walls", "ceiling", "plates", "seats"};
const Vec3 kRoomLamp(3.0, 1.5, 3.0);

std::vector<Quad> furnishedRoom() {
  const double h = kHeight;
  std::vector<Quad> quads = {
      floorQuad(0, 6, 0, 6, room_floor),          ceilingQuad(0, 6, 0, 6, room_ceiling),
      wallZ(0, 0, 6, 0, h, true, room_walls),     wallZ(6, 0, 6, 0, h, false, room_walls),
      wallX(0, 0, 6, 0, h, true, room_walls),     wallX(6, 0, 6, 0, h, false, room_walls),
  };
  const double gauss = 0.5 / std::sqrt(3.0);
  for (double u : {0.5 - gauss, 0.5 + gauss})
    for (double v : {0.5 - gauss, 0.5 + gauss}) {
      const double x = 6.0 * u, z = 6.0 * v, y = h - 0.2;
      // Facing down: counter-clockwise seen from below.
      quads.push_back({{Vec3(x - 0.5, y, z - 0.5), Vec3(x + 0.5, y, z - 0.5), Vec3(x + 0.5, y, z + 0.5), Vec3(x - 0.5, y, z + 0.5)},
                       room_plates});
    }
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      const double x = 0.75 + 0.5 * i, z = 0.75 + 0.5 * j, y = 0.45;
      quads.push_back({{Vec3(x, y, z), Vec3(x, y, z + 0.1), Vec3(x + 0.1, y, z + 0.1), Vec3(x + 0.1, y, z)}, room_seats});
    }
  return quads;
}

// Two ways a converged solve lost light that no tolerance accounts for, each transfer a little,
// each under the oracle's tolerance: the ceiling's four root samples, each just above a plate,
// called the whole floor hidden from it (and the seats); and a shooter's 2,048 link rays missed
// most seats, which then got nothing from it. Against 2 million photons, measured: before, the
// floor −33%, walls and ceiling −12%, plates −16%, seats −49%, and 243 lm lost against the 37 lm
// the photons leave on backs; now the floor −1.6%, walls −1.1%, ceiling −1.2%, plates −2.8%, and
// 54 lm. The seats still read −24%: each wall's share of them is under a tenth of the tolerance,
// so the walls' link rays still miss most of them (mutual links at 0.05: −7.4%).
TEST(FurnishedRoom, SmallReceiversAndAliasedSamplesGetTheirLight) {
  BakeOptions o;
  o.residual = 1e-3;
  o.oracle_tolerance = 1e-3;
  o.passes = 2;
  const GroupFluxes s = solveQuads(furnishedRoom(), kRoomReflectance, kRoomLamp, kLampFlux, o);
  ASSERT_TRUE(s.stats.converged);
  const PhotonTally mc = PhotonTracer(furnishedRoom(), kRoomReflectance, kRoomLamp, kLampFlux).trace(2'000'000, 20261224);
  EXPECT_EQ(mc.escaped_lm, 0.0) << "the room is closed";
  constexpr std::array<double, kRoomGroups> kBound = {0.025, 0.02, 0.02, 0.04, 0.3};
  for (int g = 0; g < kRoomGroups; ++g) {
    std::printf("[ furnished ] %-7s incident %8.2f lm, photon tracer %8.2f lm (%+.2f%%)\n", kRoomGroupName[g],
                s.incident[g], mc.incident_lm[g], 100.0 * (s.incident[g] / mc.incident_lm[g] - 1.0));
    EXPECT_NEAR(s.incident[g] / mc.incident_lm[g], 1.0, kBound[g]) << kRoomGroupName[g];
  }
  std::printf("[ furnished ] lost %.2f lm, photon tracer on backs %.2f lm\n", s.escaped, mc.on_backs_lm);
  EXPECT_NEAR(s.escaped, mc.on_backs_lm, 0.025 * kLampFlux);
}

INSTANTIATE_TEST_SUITE_P(Solvers, OpenScene, ::testing::Values(SolverKind::shooting, SolverKind::gathering),
                         solverName);

}  // namespace
}  // namespace rad
