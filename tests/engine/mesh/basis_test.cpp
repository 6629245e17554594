// The multiwavelet bases M2 and M3 against mathematics and physics: exact reproduction of
// polynomials through push and pull (quadrants, strips, any sub-rectangle), the convergence
// rate on a smooth irradiance, a penumbra against an independent Monte Carlo integration, and a
// scene of mixed bases against the flux balance and the single-basis answer.
#include "engine/mesh/basis.h"

#include "engine/mesh/hierarchy.h"
#include "engine/solver/shooting_solver.h"
#include "engine/visibility/embree_scene.h"
#include "tests/engine/energy_checks.h"
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solved_scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <numbers>
#include <random>

namespace rad {
namespace {

using test::addClosedBox;
using test::addMaterial;
using test::addQuad;

// A polynomial of degree `degree` in each of s and t, in monomials: independent of the Legendre
// representation under test.
struct Monomials {
  int degree = 0;
  double a[3][3] = {};
  double operator()(double s, double t) const {
    double sum = 0.0;
    for (int i = 0; i <= degree; ++i)
      for (int j = 0; j <= degree; ++j) sum += a[i][j] * std::pow(s, i) * std::pow(t, j);
    return sum;
  }
};

Monomials randomPolynomial(int degree, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> coefficient(-1.0, 1.0);
  Monomials p;
  p.degree = degree;
  for (auto& row : p.a)
    for (double& c : row) c = coefficient(rng);
  return p;
}

// The polynomial's coefficients on a rectangle, from its values at the Gauss points of the
// rule the basis projects with (textbook nodes: 3 points for M2, 5 for M3).
Coeffs projectOnto(BasisKind kind, const Monomials& p, const FrameRect& r) {
  const int order = basisQuadratureOrder(kind, 3);
  const std::vector<double> nodes =
      order == 5 ? std::vector<double>{0.5 - 0.5 * 0.9061798459386640, 0.5 - 0.5 * 0.5384693101056831, 0.5,
                                       0.5 + 0.5 * 0.5384693101056831, 0.5 + 0.5 * 0.9061798459386640}
                 : std::vector<double>{0.5 - 0.5 * std::sqrt(0.6), 0.5, 0.5 + 0.5 * std::sqrt(0.6)};
  EXPECT_EQ(static_cast<int>(nodes.size()), order);
  std::vector<Rgb> samples;
  for (double u : nodes)
    for (double v : nodes) samples.push_back(Rgb(p(r.s0 + u * (r.s1 - r.s0), r.t0 + v * (r.t1 - r.t0))));
  return projectSamples(kind, order, samples);
}

double valueAt(BasisKind kind, const Coeffs& c, const FrameRect& r, double s, double t) {
  return evaluate(kind, c, localU(r, s), localV(r, t)).r;
}

class Reproduction : public ::testing::TestWithParam<BasisKind> {};

// Push onto any sub-rectangle, then pull back from a partition: the polynomial is unchanged.
TEST_P(Reproduction, PushAndPullReproduceThePolynomialExactly) {
  const BasisKind kind = GetParam();
  const int degree = basisOrder(kind) - 1;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Monomials p = randomPolynomial(degree, rng);
    const FrameRect parent{unit(rng) - 1.0, unit(rng) - 1.0, unit(rng) + 0.5, unit(rng) + 0.5};
    const Coeffs c = projectOnto(kind, p, parent);
    // A random sub-rectangle: the push is exact anywhere inside it.
    const double a = unit(rng), b = unit(rng), d = unit(rng), e = unit(rng);
    const FrameRect child{parent.s0 + std::min(a, b) * (parent.s1 - parent.s0),
                          parent.t0 + std::min(d, e) * (parent.t1 - parent.t0),
                          parent.s0 + std::max(a, b) * (parent.s1 - parent.s0),
                          parent.t0 + std::max(d, e) * (parent.t1 - parent.t0)};
    const Coeffs pushed = Transfer(kind, parent, child).push(c);
    for (int k = 0; k < 10; ++k) {
      const double s = child.s0 + unit(rng) * (child.s1 - child.s0), t = child.t0 + unit(rng) * (child.t1 - child.t0);
      ASSERT_NEAR(valueAt(kind, pushed, child, s, t), p(s, t), 1e-12);
    }
    // Quadrants and widthwise strips, as childRects makes them, pulled back into the parent.
    Frame square;  // unit axes: the shape in metres is the rectangle's own
    Frame thin;
    thin.u = Vec3(10.0, 0.0, 0.0);  // ten times longer along s than t
    for (const Frame* frame : {&square, &thin}) {
      const std::vector<FrameRect> children = childRects(parent, *frame, 4.0);
      ASSERT_EQ(children.size(), 4u);
      Coeffs pulled{};
      for (const FrameRect& r : children) {
        const Transfer t(kind, parent, r);
        t.pullAdd(t.push(c), pulled);
      }
      for (int k = 0; k < basisSize(kind); ++k) ASSERT_NEAR(pulled[k].r, c[k].r, 1e-12) << k;
    }
  }
}

// The hierarchy's own pushPull: a polynomial gathered at the root, pushed to the leaves of a
// two-level mesh of quadrants and strips and pulled back, is the same function everywhere.
TEST_P(Reproduction, HierarchyPushPullKeepsThePolynomial) {
  const BasisKind kind = GetParam();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Scene scene;
  addQuad(scene, {0, 0, 0}, {8, 0, 0}, {8, 1, 0}, {0, 1, 0}, addMaterial(scene, 0.5));  // 8 × 1: strips
  const std::vector<Polygon> polygons = mergeCoplanarTriangles(scene);
  ASSERT_EQ(polygons.size(), 1u);
  const Polygon& polygon = polygons[0];
  SurfaceHierarchy h = makeHierarchy(polygon, kind);
  const auto first = splitElement(h, 0, polygon.frame, polygonPieces(polygon), 4.0);
  for (size_t c = 0; c < first.size(); ++c)
    splitElement(h, h.elements[0].first_child + static_cast<int32_t>(c), polygon.frame, first[c], 4.0);
  const Monomials p = randomPolynomial(basisOrder(kind) - 1, rng);
  h.setCoeffs(0, Field::gathered, projectOnto(kind, p, rectOf(h.elements[0])));
  pushPull(h, Rgb(0.5));
  for (int32_t e = 0; e < static_cast<int32_t>(h.elements.size()); ++e) {
    const FrameRect r = rectOf(h.elements[e]);
    for (int k = 0; k < 5; ++k) {
      const double s = r.s0 + unit(rng) * (r.s1 - r.s0), t = r.t0 + unit(rng) * (r.t1 - r.t0);
      ASSERT_NEAR(valueAt(kind, h.coeffs(e, Field::irradiance), r, s, t), p(s, t), 1e-12) << "element " << e;
      ASSERT_NEAR(valueAt(kind, h.coeffs(e, Field::radiosity), r, s, t), 0.5 * p(s, t), 1e-12) << "element " << e;
    }
  }
  EXPECT_EQ(h.elements[0].child_count, 4);
  EXPECT_EQ(h.elements.size(), 1u + 4u + 16u);
}

INSTANTIATE_TEST_SUITE_P(Bases, Reproduction, ::testing::Values(BasisKind::linear, BasisKind::quadratic),
                         [](const auto& info) { return basisName(info.param); });

// ---- convergence on a smooth irradiance -----------------------------------------------------

constexpr double kCandela = 1000.0;
const Vec3 kLight(0.3, 1.0, 0.6);  // over a 2 × 2 m floor at y = 0

double pointLightLux(const Vec3& x) {
  const Vec3 d = kLight - x;
  const double r2 = glm::dot(d, d);
  return kCandela * (d.y / std::sqrt(r2)) / r2;  // I cos θ / d²
}

// L2 error (lux·m) of the floor's solved irradiance on a uniform mesh of 4^level elements.
double uniformMeshError(BasisKind basis, int level) {
  Scene scene;
  addQuad(scene, {-1, 0, -1}, {-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, addMaterial(scene, 0.0));
  scene.lights.push_back(test::pointLight(kLight, kCandela));
  auto s = std::make_unique<test::SolvedScene>();
  s->scene = std::move(scene);
  s->polygons = mergeCoplanarTriangles(s->scene);
  s->vis = std::make_unique<EmbreeScene>(s->scene, s->polygons);
  BakeOptions options;
  options.basis = basis;
  options.refine_mesh = false;     // the mesh is the uniform one built here
  options.oracle_tolerance = 1e-15;  // every transfer goes down to the leaves
  options.passes = 1;
  options.min_element_size = 1e-6;
  s->solver = std::make_unique<ShootingSolver>(s->scene, s->polygons, *s->vis, s->store, options);
  SurfaceHierarchy& h = s->solver->solution().hierarchies[0];
  const Polygon& polygon = s->polygons[0];
  std::vector<std::pair<int32_t, Pieces>> leaves{{0, polygonPieces(polygon)}};
  for (int l = 0; l < level; ++l) {
    std::vector<std::pair<int32_t, Pieces>> next;
    for (const auto& [e, pieces] : leaves) {
      const auto children = splitElement(h, e, polygon.frame, pieces, 0.0);
      for (size_t c = 0; c < children.size(); ++c) next.push_back({h.elements[e].first_child + static_cast<int32_t>(c), children[c]});
    }
    leaves = std::move(next);
  }
  s->stats = s->solver->solve();
  // The error by a 6-point rule per axis on each leaf, against the closed form.
  static const double kX[] = {0.0337652428984240, 0.1693953067668677, 0.3806904069584015,
                              0.6193095930415985, 0.8306046932331323, 0.9662347571015760};
  static const double kW[] = {0.0856622461895852, 0.1803807865240693, 0.2339569672863455,
                              0.2339569672863455, 0.1803807865240693, 0.0856622461895852};
  double sum = 0.0;
  const Solution& sol = s->solver->solution();
  for (const auto& [e, pieces] : leaves) {
    const Element& el = sol.hierarchies[0].elements[e];
    const double area = elementArea(polygon.frame, el);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        const double ss = el.s0 + kX[i] * (el.s1 - el.s0), tt = el.t0 + kX[j] * (el.t1 - el.t0);
        const double d = luminance(sol.irradianceAt(0, ss, tt)) - pointLightLux(polygon.frame.point(ss, tt));
        sum += area * kW[i] * kW[j] * d * d;
      }
  }
  return std::sqrt(sum);
}

double fittedSlope(const std::vector<double>& log_h, const std::vector<double>& log_e) {
  const double n = static_cast<double>(log_h.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < log_h.size(); ++i) {
    sx += log_h[i];
    sy += log_e[i];
    sxx += log_h[i] * log_h[i];
    sxy += log_h[i] * log_e[i];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

TEST(BasisConvergence, L2ErrorFallsAtTheRateOfTheBasis) {
  const struct {
    BasisKind basis;
    double min_slope;
  } cases[] = {{BasisKind::haar, 0.8}, {BasisKind::linear, 1.7}, {BasisKind::quadratic, 2.5}};
  for (const auto& c : cases) {
    std::vector<double> log_h, log_e;
    for (int level = 2; level <= 5; ++level) {
      const double h = 2.0 / std::pow(2.0, level);
      const double error = uniformMeshError(c.basis, level);
      log_h.push_back(std::log(h));
      log_e.push_back(std::log(error));
      std::printf("  %-9s h = %.4f m  L2 error = %.6g lux·m\n", basisName(c.basis).c_str(), h, error);
    }
    const double slope = fittedSlope(log_h, log_e);
    std::printf("  %-9s fitted slope %.3f (at least %.1f expected)\n", basisName(c.basis).c_str(), slope, c.min_slope);
    EXPECT_GT(slope, c.min_slope) << basisName(c.basis);
  }
}

// ---- penumbra against Monte Carlo -----------------------------------------------------------

// A 1 × 1 m Lambertian emitter at y = 2 facing down, x, z ∈ [0, 1]; a black 0.6 × 0.6 m plate
// at y = 1 over x ∈ [0.55, 1.15], z ∈ [0.2, 0.8]; a black floor.
constexpr double kEmitterLuminance = 1000.0;  // cd/m²
constexpr double kPlate[4] = {0.55, 1.15, 0.2, 0.8};

// Illuminance (lux) from the emitter at floor point x(k) for sample k: uniform area samples on
// the emitter, each tested against the plate exactly (the segment crosses y = 1 where it is
// at its midpoint height); x(rng) picks the receiving point.
template <class PickPoint>
double monteCarloLux(PickPoint&& x_of, uint64_t seed, size_t samples) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double sum = 0.0;
  for (size_t k = 0; k < samples; ++k) {
    const Vec3 x = x_of(rng);
    const Vec3 y(unit(rng), 2.0, unit(rng));
    const Vec3 d = y - x;
    const double r2 = glm::dot(d, d);
    // Where the segment crosses the plate's plane y = 1.
    const double f = (1.0 - x.y) / d.y;
    const double px = x.x + f * d.x, pz = x.z + f * d.z;
    if (px >= kPlate[0] && px <= kPlate[1] && pz >= kPlate[2] && pz <= kPlate[3]) continue;
    const double cos_r = d.y / std::sqrt(r2), cos_e = cos_r;  // parallel planes
    sum += kEmitterLuminance * cos_e * cos_r / r2;  // L cos cos / r² dA, emitter area 1
  }
  return sum / static_cast<double>(samples);
}

double monteCarloLux(const Vec3& x, uint64_t seed, size_t samples) {
  return monteCarloLux([&](std::mt19937_64&) { return x; }, seed, samples);
}

// The mean illuminance over the floor square [x0, x1] × [z0, z1]: what a Haar element holds.
double monteCarloMeanLux(double x0, double z0, double x1, double z1, uint64_t seed, size_t samples) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  return monteCarloLux(
      [&](std::mt19937_64& rng) {
        const double u = unit(rng);
        return Vec3(x0 + u * (x1 - x0), 0.0, z0 + unit(rng) * (z1 - z0));
      },
      seed, samples);
}

// The unoccluded illuminance under the emitter, in closed form (Howell's corner formula).
double unoccludedLux(const Vec3& x) {
  const auto corner = [&](double a, double b) {
    // Signed: the rectangle [x, a] × [z, b] seen from x at height 2.
    const double sa = a < 0 ? -1.0 : 1.0, sb = b < 0 ? -1.0 : 1.0;
    return sa * sb * test::cornerFormFactor(std::abs(a), std::abs(b), 2.0);
  };
  const double f = corner(1.0 - x.x, 1.0 - x.z) - corner(-x.x, 1.0 - x.z) - corner(1.0 - x.x, -x.z) + corner(-x.x, -x.z);
  return std::numbers::pi * kEmitterLuminance * f;
}

std::unique_ptr<test::SolvedScene> penumbraScene(BasisKind basis) {
  Scene scene;
  const uint32_t light = addMaterial(scene, 0.0, kEmitterLuminance);
  const uint32_t black = addMaterial(scene, 0.0);
  addQuad(scene, {0, 2, 0}, {1, 2, 0}, {1, 2, 1}, {0, 2, 1}, light);  // facing −y
  addQuad(scene, {kPlate[0], 1, kPlate[2]}, {kPlate[0], 1, kPlate[3]}, {kPlate[1], 1, kPlate[3]},
          {kPlate[1], 1, kPlate[2]}, black);  // facing +y, toward the emitter
  addQuad(scene, {-2, 0, -2}, {-2, 0, 3}, {3, 0, 3}, {3, 0, -2}, black);
  BakeOptions options;
  options.basis = basis;
  options.residual = 1e-6;
  // A fine mesh: the penumbra is resolved by refinement, and this test measures what the basis
  // makes of it there.
  options.oracle_tolerance = 2e-6;
  return test::solveScene(std::move(scene), options);
}

// The floor is the polygon of area 25 m² (merging may reorder the polygons).
uint32_t floorPolygon(const test::SolvedScene& s) {
  for (uint32_t i = 0; i < s.polygons.size(); ++i)
    if (std::abs(s.polygons[i].area - 25.0) < 1e-9) return i;
  ADD_FAILURE() << "no floor";
  return 0;
}

double floorLux(const test::SolvedScene& s, const Vec3& x) {
  const Solution& sol = s.solver->solution();
  const uint32_t polygon = floorPolygon(s);
  const int32_t floor = sol.surface_of[polygon][0];
  const Vec2 st = s.polygons[polygon].frame.local(x);
  return luminance(sol.irradianceAt(static_cast<uint32_t>(floor), st.x, st.y));
}

class Penumbra : public ::testing::TestWithParam<BasisKind> {};

// Points under the penumbra (the Monte Carlo checks that 5–95% of the unoccluded light arrives).
// Three readings of the solved floor, each against its own Monte Carlo reference (10⁷ samples):
// the calculation-point query at the point (the final gather `radiosity illuminance` and
// --points give), the mean over the leaf element holding the point (what every basis's
// coefficient 0 is, and all a Haar element holds), and, for M2/M3, the polynomial's value at
// the point. The solution's two within 3%, and the query within 3% too: it gathers straight
// from the emitter with shadow rays from the point, cutting the emitter adaptively along the
// shadow edge (it read 37% off with four samples per leaf, 10% with fixed grids). A Haar leaf's
// constant read at a point off its centre is the piecewise-constant representation's own
// error, printed and held to 15% only.
TEST_P(Penumbra, FloorIlluminanceMatchesMonteCarlo) {
  const BasisKind basis = GetParam();
  const auto s = penumbraScene(basis);
  ASSERT_EQ(s->polygons.size(), 3u);
  const uint32_t floor = floorPolygon(*s);
  ASSERT_GT(glm::dot(s->polygons[floor].normal, Vec3(0, 1, 0)), 0.999);
  const Solution& sol = s->solver->solution();
  const Frame& frame = s->polygons[floor].frame;
  const SurfaceHierarchy& h = sol.hierarchies[sol.surface_of[floor][0]];
  int index = 0;
  const Vec3 points[] = {{0.45, 0, 0.5}, {0.7, 0, 0.5}, {1.5, 0, 0.5}, {1.0, 0, 0.05}, {1.9, 0, 0.3}};
  for (const Vec3& x : points) {
    const uint64_t seed = 1000 + static_cast<uint64_t>(index++);
    const double reference = monteCarloLux(x, seed, 10'000'000);
    const double open = unoccludedLux(x);
    ASSERT_GT(reference, 0.05 * open) << "not in the penumbra: " << x.x << "," << x.z;
    ASSERT_LT(reference, 0.95 * open) << "not in the penumbra: " << x.x << "," << x.z;
    const Vec2 st = frame.local(x);
    const Element& leaf = h.leafAt(st.x, st.y);
    const Vec3 a = frame.point(leaf.s0, leaf.t0), b = frame.point(leaf.s1, leaf.t1);
    const double leaf_reference = monteCarloMeanLux(std::min(a.x, b.x), std::min(a.z, b.z), std::max(a.x, b.x),
                                                    std::max(a.z, b.z), seed + 100, 10'000'000);
    const double leaf_solved = luminance(leaf.irradiance);
    const double solved = floorLux(*s, x);
    const double queried = s->luxAt(x, {0, 1, 0});  // the calculation-point query (final gather)
    const double leaf_error = std::abs(leaf_solved / leaf_reference - 1.0);
    const double point_error = std::abs(solved / reference - 1.0);
    const double query_error = std::abs(queried / reference - 1.0);
    std::printf("  %-9s (%.2f, %.2f) %.0f%% of unoccluded: Monte Carlo %.3f lux; point %.3f (error %.1f%%), "
                "query %.3f (error %.1f%%); leaf %.3f m: mean %.3f lux, Monte Carlo %.3f (error %.1f%%)\n",
                basisName(basis).c_str(), x.x, x.z, 100.0 * reference / open, reference, solved, 100.0 * point_error,
                queried, 100.0 * query_error, elementWidth(frame, leaf), leaf_solved, leaf_reference,
                100.0 * leaf_error);
    EXPECT_LT(leaf_error, 0.03) << x.x << "," << x.z;
    EXPECT_LT(query_error, 0.03) << x.x << "," << x.z;
    EXPECT_LT(point_error, basis == BasisKind::haar ? 0.15 : 0.03) << x.x << "," << x.z;
  }
  EXPECT_LE(s->stats.max_power_created_lm, 0.0);
  EXPECT_LE(s->stats.max_raw_form_factor_sum, 1.01);
}

INSTANTIATE_TEST_SUITE_P(Bases, Penumbra, ::testing::Values(BasisKind::haar, BasisKind::linear, BasisKind::quadratic),
                         [](const auto& info) { return basisName(info.param); });

// ---- mixed bases ------------------------------------------------------------------------------

// The flux-balance room of shooting_solver_test with its six walls in alternating bases: M1
// shooters reach M3 receivers and back.
TEST(MixedBases, ConserveEnergyAndMatchTheSingleBasisAnswer) {
  const double rho = 0.5, flux = 1000.0;
  const auto solveRoom = [&](bool mixed) {
    auto s = std::make_unique<test::SolvedScene>();
    addClosedBox(s->scene, {0, 0, 0}, {4, 3, 5}, addMaterial(s->scene, rho));
    s->scene.lights.push_back(test::pointLight({1.7, 2.1, 3.2}, flux / (4.0 * std::numbers::pi)));
    s->polygons = mergeCoplanarTriangles(s->scene);
    s->vis = std::make_unique<EmbreeScene>(s->scene, s->polygons);
    BakeOptions options;
    options.residual = 1e-3;
    options.oracle_tolerance = 2e-3;
    options.passes = 1;
    s->solver = std::make_unique<ShootingSolver>(s->scene, s->polygons, *s->vis, s->store, options);
    const BasisKind cycle[] = {BasisKind::haar, BasisKind::linear, BasisKind::quadratic};
    if (mixed)
      for (uint32_t i = 0; i < s->solver->solution().surfaces.size(); ++i) s->solver->setSurfaceBasis(i, cycle[i % 3]);
    s->stats = s->solver->solve();
    return s;
  };
  const auto mixed = solveRoom(true);
  const auto haar = solveRoom(false);
  const Solution& sol = mixed->solver->solution();
  ASSERT_EQ(sol.surfaces.size(), 6u);
  EXPECT_EQ(sol.hierarchies[1].basis, BasisKind::linear);
  EXPECT_EQ(sol.hierarchies[2].basis, BasisKind::quadratic);
  // Flux balance: E_mean = Φ / (A (1 − ρ)) in a closed room of uniform reflectance.
  const double area = 2.0 * (4 * 3 + 4 * 5 + 3 * 5);
  const double mean = test::meanLeafLux(sol, mixed->polygons);
  EXPECT_NEAR(mean / (flux / (area * (1.0 - rho))), 1.0, 0.02);
  test::expectClosedRoomSums(mixed->stats);
  EXPECT_LE(mixed->stats.max_power_created_lm, 0.0);
  // Wall by wall, the mean illuminance agrees with the all-Haar solve.
  for (uint32_t i = 0; i < sol.surfaces.size(); ++i) {
    const double m = luminance(sol.hierarchies[i].elements[0].irradiance);
    const double r = luminance(haar->solver->solution().hierarchies[i].elements[0].irradiance);
    EXPECT_NEAR(m / r, 1.0, 0.02) << "surface " << i;
  }
}

// ---- the element store's record --------------------------------------------------------------

TEST(HierarchyRecord, RoundTripsTheCoefficientsAndRefusesAnotherBasis) {
  Scene scene;
  addQuad(scene, {0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}, addMaterial(scene, 0.5));
  const std::vector<Polygon> polygons = mergeCoplanarTriangles(scene);
  SurfaceHierarchy h = makeHierarchy(polygons[0], BasisKind::quadratic);
  splitElement(h, 0, polygons[0].frame, polygonPieces(polygons[0]), 4.0);
  Coeffs c{};
  for (int k = 0; k < 9; ++k) c[k] = Rgb(k + 1.0, -k, 0.5 * k);
  h.setCoeffs(3, Field::radiosity, c);
  const auto bytes = hierarchyRecord(h);
  const SurfaceHierarchy back = readHierarchyRecord(bytes, BasisKind::quadratic, "surface 0");
  ASSERT_EQ(back.elements.size(), h.elements.size());
  EXPECT_EQ(back.basis, BasisKind::quadratic);
  for (int k = 0; k < 9; ++k) EXPECT_EQ(back.coeffs(3, Field::radiosity)[k], c[k]) << k;
  EXPECT_EQ(back.moments, h.moments);
  try {
    readHierarchyRecord(bytes, BasisKind::linear, "store.bin: surface 0");
    ADD_FAILURE() << "a quadratic record read as linear";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("store.bin: surface 0: stored in basis quadratic, but the surface is solved in linear"),
              std::string::npos)
        << message;
  }
  // Truncated: refused, not read past its end.
  const std::vector<std::byte> cut(bytes.begin(), bytes.end() - 8);
  EXPECT_THROW(readHierarchyRecord(cut, BasisKind::quadratic, "surface 0"), std::runtime_error);
  // The bare element array of builds before the bases reads as Haar.
  const SurfaceHierarchy haar = makeHierarchy(polygons[0]);
  std::vector<std::byte> legacy(sizeof(Element));
  std::memcpy(legacy.data(), haar.elements.data(), sizeof(Element));
  EXPECT_EQ(readHierarchyRecord(legacy, BasisKind::haar, "surface 0").elements.size(), 1u);
}

// The covered moments of a triangle inside its rectangle, against the closed forms: the area
// (φ_0) and the first moments ∫ P_1 = √3 (2·centroid − 1) × area.
TEST(HierarchyRecord, CoveredMomentsOfATriangle) {
  const FrameRect r{0.0, 0.0, 1.0, 1.0};
  const Pieces tri{{{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}};
  const BasisValues m = coveredMoments(BasisKind::quadratic, r, tri);
  EXPECT_NEAR(m[0], 0.5, 1e-14);
  const double centroid = 1.0 / 3.0;
  EXPECT_NEAR(m[3], std::sqrt(3.0) * (2.0 * centroid - 1.0) * 0.5, 1e-14);  // P_1(s) P_0(t)
  EXPECT_NEAR(m[1], std::sqrt(3.0) * (2.0 * centroid - 1.0) * 0.5, 1e-14);  // P_0(s) P_1(t)
}

}  // namespace
}  // namespace rad
