// The gathering solver (Gauss–Seidel over stored links) against closed forms and against
// shooting, and shooting's link policies against each other.
#include "engine/solver/gathering_solver.h"

#include "engine/scene/gltf_import.h"
#include "tests/engine/energy_checks.h"
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solved_scene.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <sstream>
#include <string>
#include <cmath>
#include <numbers>

namespace rad {
namespace {

using test::addClosedBox;
using test::addMaterial;
using test::addQuad;

BakeOptions gathering() {
  BakeOptions o;
  o.solver = SolverKind::gathering;
  return o;
}

TEST(GatheringSolver, DirectlyOpposedUnitSquares) {
  // An emitter of exitance 1 facing a black receiver: the receiver's mean irradiance is its
  // form factor (Howell C-11: 0.19982 at unit distance).
  Scene scene;
  const uint32_t light = addMaterial(scene, 0.0, 1.0 / std::numbers::pi);
  addQuad(scene, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, light);
  addQuad(scene, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, addMaterial(scene, 0.0));
  BakeOptions options = gathering();
  options.residual = 1e-9;
  const auto s = test::solveScene(std::move(scene), options);
  const Solution& sol = s->solver->solution();
  EXPECT_NEAR(luminance(sol.hierarchies[sol.surface_of[1][0]].elements[0].irradiance) / 0.19982, 1.0, 5e-3);
  EXPECT_TRUE(s->stats.converged);
  EXPECT_GT(s->stats.stored_links, 0u);
}

// A closed box of one material that emits and reflects: every surface shoots many times.
Scene furnace(double rho, double le) {
  Scene scene;
  addClosedBox(scene, {0, 0, 0}, {1, 1, 1}, addMaterial(scene, rho, le));
  return scene;
}

double leafLux(const Solution& s, uint32_t surface, size_t leaf) {
  size_t k = 0;
  for (const Element& e : s.hierarchies[surface].elements)
    if (e.isLeaf() && k++ == leaf) return luminance(e.irradiance);
  return -1.0;
}

TEST(LinkPolicies, NoneTopAndAllGiveTheFurnaceClosedFormAndAllCastsFewestRays) {
  const double rho = 0.5, le = 100.0;
  const double expected = std::numbers::pi * le / (1.0 - rho);
  struct Run {
    LinkPolicy policy;
    std::unique_ptr<test::SolvedScene> s;
  };
  std::vector<Run> runs;
  for (const LinkPolicy policy : {LinkPolicy::none, LinkPolicy::top, LinkPolicy::all}) {
    BakeOptions options;
    options.links = policy;
    options.residual = 1e-4;
    runs.push_back({policy, test::solveScene(furnace(rho, le), options)});
    const auto& s = *runs.back().s;
    ASSERT_TRUE(s.stats.converged);
    const Solution& sol = s.solver->solution();
    for (const auto& h : sol.hierarchies)
      for (const Element& e : h.elements)
        if (e.isLeaf()) {
          ASSERT_NEAR(luminance(e.irradiance) / expected, 1.0, 0.01) << static_cast<int>(policy);
        }
    test::expectClosedRoomSums(s.stats);
    EXPECT_LE(s.stats.max_power_created_lm, 0.0);
    // Every wall shoots more than once, so a kept interaction is used again.
    EXPECT_GT(s.stats.shots, 2 * sol.surfaces.size());
  }
  const auto& none = *runs[0].s;
  const auto& top = *runs[1].s;
  const auto& all = *runs[2].s;
  EXPECT_EQ(none.stats.top_level_links, 0u);
  EXPECT_EQ(top.stats.top_level_links, 30u);  // each of 6 walls sees the other 5
  EXPECT_EQ(top.stats.stored_links, 0u);
  EXPECT_GT(all.stats.stored_links, 0u);
  EXPECT_GE(all.stats.stored_link_bytes, all.stats.stored_links * sizeof(StoredLink));
  EXPECT_GT(all.stats.reused_shots, 0u);
  // Rays: none finds the links again at every shot; all casts neither link nor shadow rays
  // when a surface shoots again.
  EXPECT_GT(none.vis->raysCast(), top.vis->raysCast());
  EXPECT_LT(all.vis->raysCast(), top.vis->raysCast() / 2);
  // The same mesh where the mesh is the same, and the same answer within the tolerance.
  EXPECT_NEAR(test::meanLeafLux(all.solver->solution(), all.polygons) /
                  test::meanLeafLux(top.solver->solution(), top.polygons), 1.0, 2e-3);
  EXPECT_NEAR(test::meanLeafLux(none.solver->solution(), none.polygons) /
                  test::meanLeafLux(top.solver->solution(), top.polygons), 1.0, 1e-9);
  EXPECT_NEAR(leafLux(all.solver->solution(), 0, 0) / expected, 1.0, 0.01);
}

TEST(GatheringSolver, RefusesALinkCountPastTheLimit) {
  BakeOptions options = gathering();
  options.max_links = 10;
  try {
    test::solveScene(furnace(0.5, 100.0), options);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("max_links (10)"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(GatheringSolver, RefusesAnotherBasis) {
  BakeOptions options = gathering();
  options.basis = BasisKind::linear;
  EXPECT_THROW(test::solveScene(furnace(0.5, 100.0), options), InputError);
}

std::vector<double> cornellLeaves(int threads, const BakeOptions& options) {
  tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
  const auto s = test::solveScene(loadGltf(test::testData() / "scenes/cornell_box.gltf"), options);
  EXPECT_TRUE(s->stats.converged);
  EXPECT_FALSE(s->stats.shot_sums.empty());  // the sources' link sums are recorded
  EXPECT_LE(s->stats.max_raw_form_factor_sum, 1.01);
  std::vector<double> values;
  for (const auto& h : s->solver->solution().hierarchies)
    for (const Element& e : h.elements) values.push_back(luminance(e.irradiance));
  return values;
}

void expectSameWithOneThreadOrTwo(const BakeOptions& options) {
  const auto one = cornellLeaves(1, options);
  const auto two = cornellLeaves(2, options);
  ASSERT_EQ(one.size(), two.size());
  for (size_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], two[i]) << "element " << i;
}

TEST(GatheringSolver, SameAnswerWithOneThreadOrTwo) { expectSameWithOneThreadOrTwo(gathering()); }

TEST(LinkPolicies, AllGivesTheSameAnswerWithOneThreadOrTwo) {
  BakeOptions options;
  options.links = LinkPolicy::all;
  expectSameWithOneThreadOrTwo(options);
}

// 200 points of the work plane 0.8 m above the classroom floor (its largest upward polygon),
// a 20 × 10 grid over the floor's bounding box less a 10% margin, facing up.
std::vector<Vec3> workPlane(const std::vector<Polygon>& polygons) {
  const Polygon* floor = nullptr;
  for (const Polygon& p : polygons)
    if (p.normal.y > 0.999 && (!floor || p.area > floor->area)) floor = &p;
  if (!floor) return {};
  Vec3 lo(1e300), hi(-1e300);
  for (const auto& loop : floor->loops)
    for (const Vec3& x : loop) {
      lo = glm::min(lo, x);
      hi = glm::max(hi, x);
    }
  std::vector<Vec3> points;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 10; ++j)
      points.push_back({lo.x + (0.1 + 0.8 * (i + 0.5) / 20) * (hi.x - lo.x), lo.y + 0.8,
                        lo.z + (0.1 + 0.8 * (j + 0.5) / 10) * (hi.z - lo.z)});
  return points;
}

struct RadiancePoint {
  Vec3 x, n;
  double lux;
};

// The reference's rows: x,y,z,nx,ny,nz,lux.
std::vector<RadiancePoint> radianceWorkPlane() {
  std::ifstream in(test::testData() / "references/classroom_work_plane_radiance_ab6.csv");
  std::string line;
  std::getline(in, line);  // header
  std::vector<RadiancePoint> points;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::array<double, 7> v{};
    char comma = 0;
    for (size_t k = 0; k < v.size(); ++k) {
      row >> v[k];
      if (k + 1 < v.size()) row >> comma;
    }
    if (row.fail()) continue;
    points.push_back({{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, v[6]});
  }
  return points;
}

// Run by the Release suite only (over 10 minutes under ASan).
TEST(ClassroomSolvers, GatheringAndShootingAgreeOnTheWorkPlane) {
  const Scene scene = loadGltf(test::testData() / "scenes/classroom.glb");
  // At the default residual (0.01) shooting stops with 1% of the injected flux unshot and reads
  // up to 1.3% below gathering on the work plane; both are run tighter here.
  // The oracle at half its default tolerance: at 2e-4 the two meshes still resolve the shadows
  // next to the front-left desks differently (worst 0.85%, mean -0.16%). At 1e-4, since the
  // transfers lost no light behind four blocked samples, shooting reads 0.33% above gathering on
  // the mean, worst point 0.40% (shooting restores its enclosed shots' quadrature deficit,
  // gathering does not): a point is held to 0.6%, the mean, which says whether the two solvers
  // agree on the room's light, to 0.4%.
  BakeOptions options;
  options.residual = 1e-3;
  options.oracle_tolerance = 1e-4;
  const auto shooting = test::solveScene(scene, options);
  options.solver = SolverKind::gathering;
  const auto gathered = test::solveScene(scene, options);
  ASSERT_TRUE(shooting->stats.converged);
  ASSERT_TRUE(gathered->stats.converged);
  const std::vector<Vec3> points = workPlane(shooting->polygons);
  ASSERT_EQ(points.size(), 200u);
  double worst = 0.0, mean = 0.0;
  for (const Vec3& x : points) {
    const double reference = gathered->luxAt(x, {0, 1, 0});
    const double shot = shooting->luxAt(x, {0, 1, 0});
    ASSERT_GT(reference, 0.0) << x.x << "," << x.y << "," << x.z;
    worst = std::max(worst, std::abs(shot / reference - 1.0));
    mean += (shot / reference - 1.0) / static_cast<double>(points.size());
    EXPECT_NEAR(shot / reference, 1.0, 6e-3) << x.x << "," << x.y << "," << x.z;
  }
  EXPECT_LT(std::abs(mean), 4e-3);
  std::cout << "[ classroom ] work plane, shooting / gathering - 1: worst " << worst << ", mean " << mean
            << "; links stored by gathering " << gathered->stats.stored_links << ", sweeps "
            << gathered->stats.iterations << ", shots " << shooting->stats.shots << "\n";

  // Both converged answers against an independent renderer: Radiance (6 bounces) at the 400
  // work-plane points of tests/data/references (see its README). Radiance's own 4-bounce run
  // reads 1.5% below this reference on the mean. Measured: shooting +0.35% on the mean, median
  // |d| 0.42%, worst 1.7%; gathering +0.04%, 0.18%, 1.8%.
  const std::vector<RadiancePoint> radiance = radianceWorkPlane();
  ASSERT_EQ(radiance.size(), 400u);
  for (const auto* solved : {shooting.get(), gathered.get()}) {
    double sum = 0.0, sum_reference = 0.0;
    std::vector<double> differences;
    for (const RadiancePoint& r : radiance) {
      const double lux = solved->luxAt(r.x, r.n);
      sum += lux;
      sum_reference += r.lux;
      differences.push_back(std::abs(lux / r.lux - 1.0));
    }
    std::sort(differences.begin(), differences.end());
    const double mean_difference = sum / sum_reference - 1.0;
    std::cout << "[ classroom ] against Radiance: mean " << mean_difference << ", median |d| "
              << differences[differences.size() / 2] << ", worst " << differences.back() << "\n";
    EXPECT_LT(std::abs(mean_difference), 0.01);
    EXPECT_LT(differences[differences.size() / 2], 0.01);
    EXPECT_LT(differences.back(), 0.03);
  }
}

}  // namespace
}  // namespace rad
