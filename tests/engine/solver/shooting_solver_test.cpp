// The solver against physics: Howell's closed forms, the inverse-square law, the furnace
// and the flux balance of a closed room, energy conservation, and determinism.
#include "engine/solver/shooting_solver.h"

#include "engine/scene/gltf_import.h"
#include "engine/scene/luminaire.h"
#include "engine/scene/polygon.h"
#include "storage/memory_store.h"
#include "tests/engine/energy_checks.h"
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solved_scene.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <iterator>
#include <numbers>
#include <string>
#include <tuple>

namespace rad {
namespace {

using test::addClosedBox;
using test::addMaterial;
using test::addQuad;
using test::cornerFormFactor;

struct Solved : test::SolvedScene {
  // The lightmap value: the leaf holding the point on the surface whose plane contains it.
  double leafLuxAt(const Vec3& x, const Vec3& n) const {
    const Solution& s = solver->solution();
    for (uint32_t i = 0; i < s.surfaces.size(); ++i) {
      const Polygon& p = polygons[s.surfaces[i].polygon];
      if (glm::dot(s.surfaces[i].normal, n) < 0.999) continue;
      if (std::abs(glm::dot(p.normal, x) - p.plane_d) > 1e-9) continue;
      const Vec2 st = p.frame.local(x);
      if (st.x < 0 || st.x > 1 || st.y < 0 || st.y > 1) continue;
      return luminance(s.irradianceAt(i, st.x, st.y));
    }
    ADD_FAILURE() << "no surface at " << x.x << "," << x.y << "," << x.z;
    return 0.0;
  }
  // Area-weighted mean irradiance over every surface (inside the polygons).
  double meanLux() const { return test::meanLeafLux(solver->solution(), polygons); }
};

std::unique_ptr<Solved> solve(Scene scene, const BakeOptions& options = {}) {
  return test::solveScene<Solved>(std::move(scene), options);
}

// Two unit squares: an emitter of exitance 1 and a black receiver. The receiver's mean
// irradiance is then its form factor to the emitter.
double receiverFormFactor(const Vec3 (&emitter)[4], const Vec3 (&receiver)[4], BasisKind basis) {
  Scene scene;
  const uint32_t light = addMaterial(scene, 0.0, 1.0 / std::numbers::pi);
  const uint32_t black = addMaterial(scene, 0.0);
  addQuad(scene, emitter[0], emitter[1], emitter[2], emitter[3], light);
  addQuad(scene, receiver[0], receiver[1], receiver[2], receiver[3], black);
  BakeOptions options;
  options.residual = 1e-9;
  options.basis = basis;
  const auto s = solve(std::move(scene), options);
  const Solution& sol = s->solver->solution();
  const int32_t r = sol.surface_of[1][0];
  return luminance(sol.hierarchies[r].elements[0].irradiance);
}

// Every closed form holds in each basis: M1 (Haar), M2 (bilinear), M3 (biquadratic).
class Basis : public ::testing::TestWithParam<BasisKind> {
 protected:
  BakeOptions options() const {
    BakeOptions o;
    o.basis = GetParam();
    return o;
  }
};

std::string basisParamName(const ::testing::TestParamInfo<BasisKind>& info) { return basisName(info.param); }

TEST_P(Basis, DirectlyOpposedUnitSquares) {
  const Vec3 emitter[4] = {{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}};  // facing −z
  const Vec3 receiver[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};  // facing +z
  EXPECT_NEAR(receiverFormFactor(emitter, receiver, GetParam()) / 0.19982, 1.0, 5e-3);
}

TEST_P(Basis, PerpendicularUnitSquaresSharingAnEdge) {
  const Vec3 emitter[4] = {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}};  // y = 0, facing +y
  const Vec3 receiver[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};  // z = 0, facing +z
  EXPECT_NEAR(receiverFormFactor(emitter, receiver, GetParam()) / 0.20004, 1.0, 5e-3);
}

TEST_P(Basis, PointLightAboveBlackFloorFollowsInverseSquare) {
  Scene scene;
  const uint32_t black = addMaterial(scene, 0.0);
  addQuad(scene, {-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}, black);
  scene.lights.push_back(test::pointLight({0, 2, 0}, 1000.0));
  const auto s = solve(std::move(scene), options());
  for (const Vec3 x : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 1), Vec3(-3, 0, 4), Vec3(6, 0, -6)}) {
    const Vec3 d = Vec3(0, 2, 0) - x;
    const double expected = 1000.0 * (2.0 / glm::length(d)) / glm::dot(d, d);
    EXPECT_NEAR(s->luxAt(x, {0, 1, 0}) / expected, 1.0, 0.01) << x.x << "," << x.z;
  }
  // The lightmap holds element averages whose error the oracle bounds in flux, not
  // relative to the local level: it is tight where the light falls, looser far out.
  for (const Vec3 x : {Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(1, 0, 1)}) {
    const Vec3 d = Vec3(0, 2, 0) - x;
    const double expected = 1000.0 * (2.0 / glm::length(d)) / glm::dot(d, d);
    EXPECT_NEAR(s->leafLuxAt(x, {0, 1, 0}) / expected, 1.0, 0.03) << x.x << "," << x.z;
  }
  EXPECT_LE(s->stats.max_power_created_lm, 0.0);
}

TEST_P(Basis, LambertianEmitterAboveBlackFloor) {
  Scene scene;
  const double L = 1000.0;
  const uint32_t light = addMaterial(scene, 0.0, L);
  const uint32_t black = addMaterial(scene, 0.0);
  addQuad(scene, {0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}, light);  // y = 1, facing −y
  addQuad(scene, {-5, 0, -5}, {-5, 0, 5}, {5, 0, 5}, {5, 0, -5}, black);
  const auto s = solve(std::move(scene), options());
  const double pi_l = std::numbers::pi * L;
  const struct {
    Vec3 x;
    double f;
  } cases[] = {
      {{0.5, 0, 0.5}, 4.0 * cornerFormFactor(0.5, 0.5, 1.0)},
      {{0.0, 0, 0.0}, cornerFormFactor(1.0, 1.0, 1.0)},
      {{1.5, 0, 0.5}, 2.0 * (cornerFormFactor(1.5, 0.5, 1.0) - cornerFormFactor(0.5, 0.5, 1.0))},
  };
  for (const auto& c : cases) {
    EXPECT_NEAR(s->luxAt(c.x, {0, 1, 0}) / (pi_l * c.f), 1.0, 0.02) << c.x.x << "," << c.x.z;
  }
}

INSTANTIATE_TEST_SUITE_P(Bases, Basis,
                         ::testing::Values(BasisKind::haar, BasisKind::linear, BasisKind::quadratic),
                         basisParamName);

// Reflectance, basis, and the solver (shooting, or the gathering solver over stored links).
using ClosedRoomCase = std::tuple<double, BasisKind, SolverKind>;
class Furnace : public ::testing::TestWithParam<ClosedRoomCase> {};

std::string closedRoomCaseName(const ::testing::TestParamInfo<ClosedRoomCase>& info) {
  return "rho" + std::to_string(static_cast<int>(std::round(100 * std::get<0>(info.param)))) + "_" +
         basisName(std::get<1>(info.param)) +
         (std::get<2>(info.param) == SolverKind::gathering ? "_gathering" : "_shooting");
}

TEST_P(Furnace, ClosedBoxReachesTheClosedForm) {
  const double rho = std::get<0>(GetParam());
  const double le = 100.0;
  Scene scene;
  addClosedBox(scene, {0, 0, 0}, {1, 1, 1}, addMaterial(scene, rho, le));
  BakeOptions options;
  options.residual = 1e-4;
  options.basis = std::get<1>(GetParam());
  options.solver = std::get<2>(GetParam());
  const auto s = solve(std::move(scene), options);
  ASSERT_TRUE(s->stats.converged);
  const double expected = std::numbers::pi * le / (1.0 - rho);
  const struct {
    Vec3 x, n;
  } points[] = {
      {{0.5, 0, 0.5}, {0, 1, 0}},      {{0.005, 0, 0.005}, {0, 1, 0}}, {{0.995, 0.002, 0}, {0, 0, 1}},
      {{0, 0.5, 0.999}, {1, 0, 0}},    {{0.5, 1, 0.5}, {0, -1, 0}},    {{0.3, 0.6, 0.4}, {0.6, 0.8, 0}},
  };
  for (const auto& p : points) {
    EXPECT_NEAR(s->luxAt(p.x, p.n) / expected, 1.0, 0.01) << p.x.x << "," << p.x.y << "," << p.x.z;
  }
  // Every element, the ones in the corners included.
  const Solution& sol = s->solver->solution();
  for (const auto& h : sol.hierarchies) {
    for (int32_t i = 0; i < static_cast<int32_t>(h.elements.size()); ++i) {
      const Element& e = h.elements[i];
      if (!e.isLeaf()) continue;
      ASSERT_NEAR(luminance(e.irradiance) / expected, 1.0, 0.01);
      // The polynomial, not only its mean, is the constant inside the element (its slope
      // carries the quadrature error of the near-singular corners, hence 2%).
      for (const double u : {0.25, 0.75})
        for (const double v : {0.25, 0.75})
          ASSERT_NEAR(luminance(evaluate(h.basis, h.coeffs(i, Field::irradiance), u, v)) / expected, 1.0, 0.02);
    }
  }
  test::expectClosedRoomSums(s->stats);
  EXPECT_LE(s->stats.max_power_created_lm, 0.0);
}

// Every basis with shooting; the gathering solver has the Haar basis only.
const auto kShootingCases =
    ::testing::Combine(::testing::Values(0.5, 0.9),
                       ::testing::Values(BasisKind::haar, BasisKind::linear, BasisKind::quadratic),
                       ::testing::Values(SolverKind::shooting));
const auto kGatheringCases = ::testing::Combine(::testing::Values(0.5, 0.9), ::testing::Values(BasisKind::haar),
                                                ::testing::Values(SolverKind::gathering));

INSTANTIATE_TEST_SUITE_P(Reflectance, Furnace, kShootingCases, closedRoomCaseName);

// The triangulated input: each triangle's frame rectangle is twice its area and reaches past
// the triangle's hypotenuse, behind the box's other walls; no light may be lost there.
TEST_P(Basis, TriangulatedFurnaceReachesTheClosedForm) {
  const double rho = 0.5, le = 100.0;
  Scene scene;
  addClosedBox(scene, {0, 0, 0}, {1, 1, 1}, addMaterial(scene, rho, le));
  BakeOptions o = options();
  o.residual = 1e-4;
  o.input_geometry = InputGeometry::triangles;
  const auto s = solve(std::move(scene), o);
  ASSERT_TRUE(s->stats.converged);
  ASSERT_EQ(s->polygons.size(), 12u);
  const double expected = std::numbers::pi * le / (1.0 - rho);
  for (const Vec3 x : {Vec3(0.5, 0, 0.5), Vec3(0.2, 0, 0.7), Vec3(0.8, 0, 0.1), Vec3(0.05, 0, 0.95)})
    EXPECT_NEAR(s->luxAt(x, {0, 1, 0}) / expected, 1.0, 0.01) << x.x << "," << x.z;
  EXPECT_NEAR(test::meanLeafLux(s->solver->solution(), s->polygons) / expected, 1.0, 0.01);
  // Light lost off a triangle would show as a sum short of 1. The polynomial bases overshoot by
  // up to 2.3% (their projection, extended past the hypotenuse by a constant, integrated over
  // the triangle), Haar by 1.1%; the shot is scaled back to 1, so no light is created.
  test::expectClosedRoomSums(s->stats, 0.03);
}
INSTANTIATE_TEST_SUITE_P(Gathering, Furnace, kGatheringCases, closedRoomCaseName);

class FluxBalance : public ::testing::TestWithParam<ClosedRoomCase> {};

TEST_P(FluxBalance, MeanIlluminanceOfAClosedRoom) {
  const double rho = std::get<0>(GetParam());
  const double flux = 1000.0;
  Scene scene;
  addClosedBox(scene, {0, 0, 0}, {4, 3, 5}, addMaterial(scene, rho));
  scene.lights.push_back(test::pointLight({1.7, 2.1, 3.2}, flux / (4.0 * std::numbers::pi)));
  BakeOptions options;
  options.residual = 1e-3;
  // The mean is a global balance that neither the mesh nor the order effect changes, so a
  // coarse mesh and one pass answer it (and keep the sanitizer run short).
  options.oracle_tolerance = 2e-3;
  options.passes = 1;
  options.basis = std::get<1>(GetParam());
  options.solver = std::get<2>(GetParam());
  const auto s = solve(std::move(scene), options);
  const double area = 2.0 * (4 * 3 + 4 * 5 + 3 * 5);
  EXPECT_NEAR(s->meanLux() / (flux / (area * (1.0 - rho))), 1.0, 0.02);
  test::expectClosedRoomSums(s->stats);
  EXPECT_LE(s->stats.max_power_created_lm, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Reflectance, FluxBalance, kShootingCases, closedRoomCaseName);
INSTANTIATE_TEST_SUITE_P(Gathering, FluxBalance, kGatheringCases, closedRoomCaseName);

std::vector<double> cornellLeaves(int threads) {
  tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
  const auto s = solve(loadGltf(test::testData() / "scenes/cornell_box.gltf"));
  std::vector<double> values;
  for (const auto& h : s->solver->solution().hierarchies)
    for (const Element& e : h.elements) values.push_back(luminance(e.irradiance));
  EXPECT_LE(s->stats.max_raw_form_factor_sum, 1.01);
  EXPECT_LE(s->stats.max_power_created_lm, 0.0);
  return values;
}

TEST(ShootingSolver, SameAnswerWithOneThreadOrTwo) {
  const auto one = cornellLeaves(1);
  const auto two = cornellLeaves(2);
  ASSERT_EQ(one.size(), two.size());
  for (size_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], two[i]) << "element " << i;
}

// The direct pass's culling (LightCulling): a point light in room A,
// which opens through a door into room B; room C beyond is sealed. Every surface is black, so
// what a surface holds is the light's direct flux. Room B receives I Ω_door exactly (the solid
// angle of the door from the light, by the corner formula), on its walls and floor and on small
// cubes that few of the light's rays meet; room C receives nothing, and its surfaces are culled.
TEST(DirectPass, LightThroughADoorReachesTheNextRoomAndNoneTheSealedOne) {
  Scene scene;
  // A black material per room (A, B, C along x, 4 m each), so that no polygon spans two rooms
  // and a surface's material says whose flux it holds.
  const uint32_t room_material[3] = {addMaterial(scene, 0.0), addMaterial(scene, 0.0), addMaterial(scene, 0.0)};
  // An axis-aligned rectangle at x = X facing −x (into the room before it) or +x.
  const auto wallX = [&](double x, double y0, double y1, double z0, double z1, bool facing_plus, int room) {
    if (facing_plus)
      addQuad(scene, {x, y0, z0}, {x, y1, z0}, {x, y1, z1}, {x, y0, z1}, room_material[room]);
    else
      addQuad(scene, {x, y0, z0}, {x, y0, z1}, {x, y1, z1}, {x, y1, z0}, room_material[room]);
  };
  const double h = 3.0, depth = 4.0;
  for (int room = 0; room < 3; ++room) {
    const double x0 = 4.0 * room, x1 = x0 + 4.0;
    const uint32_t m = room_material[room];
    addQuad(scene, {x0, 0, 0}, {x0, 0, depth}, {x1, 0, depth}, {x1, 0, 0}, m);              // floor, +y
    addQuad(scene, {x0, h, 0}, {x1, h, 0}, {x1, h, depth}, {x0, h, depth}, m);              // ceiling, −y
    addQuad(scene, {x0, 0, 0}, {x1, 0, 0}, {x1, h, 0}, {x0, h, 0}, m);                      // z = 0, +z
    addQuad(scene, {x0, 0, depth}, {x0, h, depth}, {x1, h, depth}, {x1, 0, depth}, m);      // z = depth, −z
  }
  wallX(0.0, 0, h, 0, depth, true, 0);
  wallX(12.0, 0, h, 0, depth, false, 2);
  // A–B: a door 1 m wide and 2.2 m high in the middle; B–C: closed.
  const double door_z0 = 1.5, door_z1 = 2.5, door_top = 2.2;
  for (const bool plus : {false, true}) {
    const int a = plus ? 1 : 0;
    wallX(4.0, 0, h, 0, door_z0, plus, a);
    wallX(4.0, 0, h, door_z1, depth, plus, a);
    wallX(4.0, door_top, h, door_z0, door_z1, plus, a);
    wallX(8.0, 0, h, 0, depth, plus, plus ? 2 : 1);
  }
  // 10 cm cubes on the floors of B (in the door's light) and C: surfaces few of the light's
  // rays meet.
  const auto cube = [&](const Vec3& lo, int room) {
    const Vec3 hi = lo + Vec3(0.1);
    const uint32_t m = room_material[room];
    addQuad(scene, {lo.x, hi.y, lo.z}, {lo.x, hi.y, hi.z}, {hi.x, hi.y, hi.z}, {hi.x, hi.y, lo.z}, m);  // top, +y
    addQuad(scene, {lo.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {lo.x, hi.y, hi.z}, {lo.x, lo.y, hi.z}, m);  // −x
    addQuad(scene, {lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z}, m);  // −z
    addQuad(scene, {lo.x, lo.y, hi.z}, {lo.x, hi.y, hi.z}, {hi.x, hi.y, hi.z}, {hi.x, lo.y, hi.z}, m);  // +z
  };
  for (const double x : {5.5, 6.5, 7.5}) cube({x, 0.0, 1.95}, 1);
  for (const double x : {9.0, 10.5}) cube({x, 0.0, 1.95}, 2);
  const Vec3 light(2.0, 2.5, 2.0);
  const double candela = 1000.0;
  scene.lights.push_back(test::pointLight(light, candela));
  BakeOptions options;
  options.oracle_tolerance = 2e-4;
  const auto s = solve(std::move(scene), options);
  const Solution& sol = s->solver->solution();
  // Each room's received flux (its leaves' irradiance over their area), and how many of its
  // surfaces face the light (the side test, before any culling by rays).
  double flux[3] = {0.0, 0.0, 0.0};
  size_t facing[3] = {0, 0, 0};
  for (uint32_t i = 0; i < sol.surfaces.size(); ++i) {
    const Polygon& p = s->polygons[sol.surfaces[i].polygon];
    const int room = static_cast<int>(std::find(std::begin(room_material), std::end(room_material), p.material) -
                                      std::begin(room_material));
    ASSERT_LT(room, 3);
    for (const Element& e : sol.hierarchy(i)->elements)
      if (e.isLeaf()) flux[room] += elementArea(p.frame, e) * e.coverage * luminance(e.irradiance);
    if (lightCanReachSide(s->scene.lights[0], p.frame, sol.surfaces[i].normal)) ++facing[room];
  }
  // The door seen from the light: the rectangle y ∈ [0, 2.2], z ∈ [1.5, 2.5] at distance 2.
  const double c = 4.0 - light.x;
  const auto corner = [&](double u, double w) { return std::atan(u * w / (c * std::sqrt(u * u + w * w + c * c))); };
  const double u0 = 0.0 - light.y, u1 = door_top - light.y, w0 = door_z0 - light.z, w1 = door_z1 - light.z;
  const double through_door = candela * (corner(u1, w1) - corner(u0, w1) - corner(u1, w0) + corner(u0, w0));
  const double total = 4.0 * std::numbers::pi * candela;
  std::cout << "[ direct pass ] flux into room B " << flux[1] << " lm (I × door solid angle " << through_door
            << "), rooms A + B " << flux[0] + flux[1] << " of " << total << ", C " << flux[2] << "; pairs "
            << s->stats.direct_light_pairs << " of " << facing[0] + facing[1] + facing[2] << " facing\n";
  // 0.9727 before an element whose Gauss points were all in shadow was refined where its
  // probes found the door's light (the same with and without the culling).
  EXPECT_NEAR(flux[1] / through_door, 1.0, 0.01);
  EXPECT_NEAR((flux[0] + flux[1]) / total, 1.0, 1e-3);
  EXPECT_EQ(flux[2], 0.0);
  // A cube's top in the door's light, at its centre: I cos θ / d².
  const Vec3 top(5.55, 0.1, 2.0);
  const double d = glm::length(light - top);
  EXPECT_NEAR(s->leafLuxAt(top, {0, 1, 0}) / (candela * (light.y - top.y) / (d * d * d)), 1.0, 0.02);
  // Every surface of C facing the light was culled (and more of A's and B's that it cannot see).
  EXPECT_GT(facing[2], 0u);
  EXPECT_LE(s->stats.direct_light_pairs, facing[0] + facing[1]);
}

// The closure of enclosed shooters: in a closed room every shooter is enclosed and its small
// quadrature deficits are restored; with one face of the room missing no shooter is, and the
// light that leaves through the opening stays lost (nothing is invented for an open scene).
TEST(Closure, RestoresEnclosedShotsOnlyAndNeverCreatesLight) {
  const auto solveRoom = [](bool closed) {
    Scene scene;
    const uint32_t m = addMaterial(scene, 0.9);
    const Vec3 lo(0, 0, 0), hi(4, 3, 5);
    addClosedBox(scene, lo, hi, m);
    if (!closed) {  // drop the ceiling (the second quad addClosedBox adds)
      scene.triangles.erase(scene.triangles.begin() + 2, scene.triangles.begin() + 4);
      scene.primitives[0].triangle_count = static_cast<uint32_t>(scene.triangles.size());
      scene.input_triangles = scene.triangles.size();
    }
    scene.lights.push_back(test::pointLight({1.7, 2.1, 3.2}, 1000.0 / (4.0 * std::numbers::pi)));
    BakeOptions options;
    options.residual = 1e-3;
    options.oracle_tolerance = 2e-3;
    options.passes = 1;
    return solve(std::move(scene), options);
  };
  const auto closed = solveRoom(true);
  EXPECT_GT(closed->stats.closed_shots, 0u);
  EXPECT_GT(closed->stats.max_closure_deficit, 0.0);
  test::expectClosedRoomSums(closed->stats);
  // ρ = 0.9: the closed form Φ / (S (1 − ρ)) within 1%.
  const double area = 2.0 * (4 * 3 + 4 * 5 + 3 * 5);
  EXPECT_NEAR(closed->meanLux() / (1000.0 / (area * 0.1)), 1.0, 0.01);
  const auto open = solveRoom(false);
  ASSERT_EQ(open->polygons.size(), 5u);
  EXPECT_EQ(open->stats.closed_shots, 0u);
  EXPECT_EQ(open->stats.enclosed_shots, 0u);
  EXPECT_LE(open->stats.max_power_created_lm, 0.0);
  // Every shot of the open room sends part of its light out: the sums stay well below 1.
  EXPECT_LT(open->stats.max_raw_form_factor_sum, 0.99);
}

}  // namespace
}  // namespace rad
