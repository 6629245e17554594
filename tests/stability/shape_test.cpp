// Bad shapes: slivers, T-junctions, coincident and overlapping faces, room corners, zero-area
// and repeated-vertex triangles, a face wound the wrong way, zero-thickness walls. Each must
// stay finite; where a closed form exists it is the furnace: a closed box of luminance Le and
// reflectance ρ everywhere reads E = π·Le / (1 − ρ) at every point, whatever its walls'
// tessellation, because every point sees the same radiosity all round.
#include "engine/bake.h"
#include "tests/stability/room_gltf.h"
#include "tests/stability/stability_checks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iterator>
#include <memory>
#include <numbers>
#include <string>

namespace rad {
namespace {

using test::addClosedBox;
using test::addMaterial;
using test::addQuad;
using test::cornerFormFactor;

constexpr double kRho = 0.5, kLe = 100.0;

// The unit box's six inward faces (from addClosedBox, so the winding is the fixtures' own), each
// handed to `face` as its corners a-b-c-d to tessellate as a case likes.
using FaceBuilder = std::function<void(Scene&, int face, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d)>;
void addBoxFaces(Scene& scene, const Vec3& lo, const Vec3& hi, uint32_t material, const FaceBuilder& face) {
  Scene box;
  addClosedBox(box, lo, hi, material);
  for (int f = 0; f < 6; ++f) {
    const Triangle& t0 = box.triangles[2 * f];
    const Triangle& t1 = box.triangles[2 * f + 1];  // addQuad: (a, b, c) then (a, c, d)
    face(scene, f, t0.p[0], t0.p[1], t0.p[2], t1.p[2]);
  }
}

// Points of the unit box with their inward normals: faces, a millimetre from edges and corners
// (the near-singular touching walls), and in the air.
struct BoxPoint {
  Vec3 x, n;
};
const BoxPoint kPoints[] = {{{0.5, 0, 0.5}, {0, 1, 0}},        {{0.001, 0, 0.001}, {0, 1, 0}},
                            {{0.999, 0.001, 0}, {0, 0, 1}},    {{0, 0.5, 0.999}, {1, 0, 0}},
                            {{0.5, 1, 0.5}, {0, -1, 0}},       {{1, 0.999, 0.999}, {-1, 0, 0}},
                            {{0.3, 0.6, 0.4}, {0.6, 0.8, 0}},  {{0.7, 0.2, 0.9}, {0, 0, -1}}};

std::unique_ptr<test::SolvedScene> solveFurnace(Scene scene, InputGeometry geometry = InputGeometry::polygons,
                                                double mutual_link_share = 0.0) {
  BakeOptions options;
  options.residual = 1e-4;
  options.input_geometry = geometry;
  options.mutual_link_share = mutual_link_share;
  auto s = test::solveScene(std::move(scene), options);
  EXPECT_TRUE(s->stats.converged);
  return s;
}

// The furnace's closed form at every point, over the mean and at every leaf element, and nothing
// not finite.
void expectFurnace(const test::SolvedScene& s, const std::string& name, bool leaves = true, double tolerance = 0.01) {
  const double expected = test::furnaceLux(kLe, kRho);
  for (const BoxPoint& p : kPoints) {
    const double lux = s.luxAt(p.x, p.n);
    ASSERT_TRUE(std::isfinite(lux));
    EXPECT_NEAR(lux / expected, 1.0, tolerance) << name << " at " << p.x.x << "," << p.x.y << "," << p.x.z;
  }
  const Solution& sol = s.solver->solution();
  double lo = 1e300, hi = 0.0;
  for (const SurfaceHierarchy& h : sol.hierarchies)
    for (const Element& e : h.elements)
      if (e.isLeaf() && e.coverage > 0.0) {
        lo = std::min(lo, luminance(e.irradiance));
        hi = std::max(hi, luminance(e.irradiance));
      }
  // The leaves are element averages whose error the oracle bounds in flux, not per element (see
  // Basis.PointLightAboveBlackFloorFollowsInverseSquare): held to twice the points' tolerance.
  if (leaves) {
    EXPECT_NEAR(lo / expected, 1.0, 2 * tolerance) << name << ": the darkest leaf";
    EXPECT_NEAR(hi / expected, 1.0, 2 * tolerance) << name << ": the brightest leaf";
  }
  const double mean = test::meanLeafLux(sol, s.polygons);
  EXPECT_NEAR(mean / expected, 1.0, tolerance) << name;
  test::reportMeasured(name + " furnace mean lux (leaves " + std::to_string(lo / expected) + " to " +
                           std::to_string(hi / expected) + ")",
                       mean, expected);
  test::expectFiniteSolution(sol);
  test::expectEnergyKept(s.stats);
}

// Each wall: along one edge eight strips 1 mm wide and one 0.1 mm wide (triangles of aspect 1000
// and 10 000), then the rest of the wall; merged back into one polygon per wall. (Tiling whole
// walls with 1500 strips each also holds, but its 3000-triangle polygons take over ten minutes
// to solve: the emitter clip runs over every triangle of a polygon.)
void addSliverFace(Scene& sc, int, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double cuts[] = {0, 1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3, 7e-3, 8e-3, 8.1e-3, 1.0};
  for (size_t k = 0; k + 1 < std::size(cuts); ++k)
    addQuad(sc, a + cuts[k] * (b - a), a + cuts[k + 1] * (b - a), d + cuts[k + 1] * (c - d), d + cuts[k] * (c - d), 0);
}

TEST(Shape, SliversOfAspect1000AndMore) {
  Scene scene;
  addBoxFaces(scene, {0, 0, 0}, {1, 1, 1}, addMaterial(scene, kRho, kLe), addSliverFace);
  ASSERT_EQ(scene.triangles.size(), 6u * 10 * 2);
  const auto s = solveFurnace(std::move(scene));
  EXPECT_EQ(s->polygons.size(), 6u) << "the slivers merge into their walls";
  expectFurnace(*s, "slivers");
}

// Triangulated input: each wall is a 1 mm strip along one edge (two triangles of aspect 1000)
// and the rest, every triangle its own surface. `mutual_link_share` as in BakeOptions.
std::unique_ptr<test::SolvedScene> solveSliverTriangles(double mutual_link_share = 0.01) {
  Scene scene;
  addBoxFaces(scene, {0, 0, 0}, {1, 1, 1}, addMaterial(scene, kRho, kLe),
              [](Scene& sc, int, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
                const Vec3 ab = a + 1e-3 * (b - a), dc = d + 1e-3 * (c - d);
                addQuad(sc, a, ab, dc, d, 0);
                addQuad(sc, ab, b, c, dc, 0);
              });
  auto s = solveFurnace(std::move(scene), InputGeometry::triangles, mutual_link_share);
  EXPECT_EQ(s->polygons.size(), 24u);
  return s;
}

// The balance: the mean of the leaves (and nothing not finite, no light made), with the default
// links (each surface's own rays).
TEST(Shape, SliverTrianglesKeepTheFurnaceMean) {
  const auto s = solveSliverTriangles(0.0);
  const double mean = test::meanLeafLux(s->solver->solution(), s->polygons);
  test::reportMeasured("sliver triangles furnace mean lux", mean, test::furnaceLux(kLe, kRho));
  EXPECT_NEAR(mean / test::furnaceLux(kLe, kRho), 1.0, 0.01);
  test::expectFiniteSolution(s->solver->solution());
  test::expectEnergyKept(s->stats);
}

// Point by point, leaf by leaf and the mean, with mutual links (mutual_link_share 0.01,
// LinkSet::findMutual). With each surface's own rays only (the default), the 1 mm
// strips are found by few other surfaces' rays and stay nearly dark (one at 1.6e-5 of the closed
// form), and a point a millimetre from the floor's corner reads 0.871; mutual, every point is
// within 0.3%. The leaves: 0.983 to 1.007 of the closed form. Before every shooter deposited on
// a partly covered element through the same Gauss points (kPartialElementQuadrature in the
// solver), 0.982 to 1.027: the quarter-covered leaves along the big triangles' long edges, next
// to the walls' corners, took the near walls' transfer at order 6 and the far ones' at 3, and
// the mean over the points inside differs between the two sets. A finer oracle did not mend it
// (tolerance 1e-4: 0.970 to 1.054): the small leaves carry little flux, which is what it bounds.
TEST(Shape, SliverTrianglesMeetTheFurnaceAtEveryPointAndLeaf) {
  expectFurnace(*solveSliverTriangles(), "sliver triangles");
}

// Each wall: its left half one quad, its right half three of unequal height, so the halves
// meet along an edge that has vertices on one side only (T-junctions); they stay separate
// polygons that touch.
void addTJunctionFace(Scene& sc, int, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 ab = 0.5 * (a + b), dc = 0.5 * (d + c);
  addQuad(sc, a, ab, dc, d, 0);
  const auto right = [&](double v) { return ab + v * (dc - ab); };
  const auto edge = [&](double v) { return b + v * (c - b); };
  const double cuts[] = {0.0, 0.3, 0.45, 1.0};
  for (int k = 0; k < 3; ++k) addQuad(sc, right(cuts[k]), edge(cuts[k]), edge(cuts[k + 1]), right(cuts[k + 1]), 0);
}

TEST(Shape, UnevenTilingWithTJunctions) {
  Scene scene;
  addBoxFaces(scene, {0, 0, 0}, {1, 1, 1}, addMaterial(scene, kRho, kLe), addTJunctionFace);
  expectFurnace(*solveFurnace(std::move(scene)), "T-junctions");
}

std::unique_ptr<test::SolvedScene> solveTriangulatedTJunctions() {
  Scene scene;
  addBoxFaces(scene, {0, 0, 0}, {1, 1, 1}, addMaterial(scene, kRho, kLe), addTJunctionFace);
  return solveFurnace(std::move(scene), InputGeometry::triangles);
}

// The points, the mean and the leaves: 0.989 to 1.011 of the closed form (before the partly
// covered elements' one point set, as for the sliver triangles above: 0.970 to 1.019).
TEST(Shape, TriangulatedInputWithTJunctions) {
  expectFurnace(*solveTriangulatedTJunctions(), "triangulated T-junctions");
}

// The triangulated input of the plain box (it once lost 13–27% of its light), in a room
// that is not a cube.
TEST(Shape, TriangulatedFurnaceRoom) {
  Scene scene;
  addClosedBox(scene, {0, 0, 0}, {1, 0.75, 1.25}, addMaterial(scene, kRho, kLe));
  const auto s = solveFurnace(std::move(scene), InputGeometry::triangles);
  ASSERT_EQ(s->polygons.size(), 12u);
  const double expected = test::furnaceLux(kLe, kRho);
  for (const Vec3 x : {Vec3(0.5, 0, 0.6), Vec3(0.1, 0, 1.2), Vec3(0.9, 0, 0.05)})
    EXPECT_NEAR(s->luxAt(x, {0, 1, 0}) / expected, 1.0, 0.01) << x.x << "," << x.z;
  const double mean = test::meanLeafLux(s->solver->solution(), s->polygons);
  test::reportMeasured("triangulated furnace room mean lux", mean, expected);
  EXPECT_NEAR(mean / expected, 1.0, 0.01);
  test::expectFiniteSolution(s->solver->solution());
  test::expectEnergyKept(s->stats);
}

// The floor twice over at the same place, or a quad lying on a wall over part of it: each copy
// sees the same box, so the closed form holds for all of them.
Scene furnaceWithCoincidentFloor() {
  Scene scene;
  const uint32_t m = addMaterial(scene, kRho, kLe);
  addClosedBox(scene, {0, 0, 0}, {1, 1, 1}, m);
  addQuad(scene, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, m);
  return scene;
}
Scene furnaceWithOverlappingQuad() {
  Scene scene;
  const uint32_t m = addMaterial(scene, kRho, kLe);
  addClosedBox(scene, {0, 0, 0}, {1, 1, 1}, m);
  addQuad(scene, {0.2, 0.1, 0}, {0.9, 0.1, 0}, {0.9, 0.7, 0}, {0.2, 0.7, 0}, m);  // on the z = 0 wall
  return scene;
}

// Stable (finite, no light made); the cases below hold it to the closed form.
TEST(Shape, OverlappingCoplanarQuadStaysFinite) {
  const auto s = solveFurnace(furnaceWithOverlappingQuad());
  test::expectFiniteSolution(s->solver->solution());
  test::expectEnergyKept(s->stats);
  const double mean = test::meanLeafLux(s->solver->solution(), s->polygons);
  test::reportMeasured("overlapping quad: floor middle", s->luxAt({0.5, 0, 0.5}, {0, 1, 0}), test::furnaceLux(kLe, kRho));
  test::reportMeasured("overlapping quad: mean", mean, test::furnaceLux(kLe, kRho));
  EXPECT_NEAR(mean / test::furnaceLux(kLe, kRho), 1.0, 0.01) << "the balance holds overall";
}

TEST(Shape, CoincidentFloorMeetsTheFurnace) {
  expectFurnace(*solveFurnace(furnaceWithCoincidentFloor()), "coincident floor");
}

// Point by point and leaf by leaf: the quad is the surface where it lies and the wall keeps the
// rest (hideCoplanarOverlaps). Before, both emitted and reflected there: 1.114 of the closed
// form at the floor's middle, leaves 0.923 to 1.190.
TEST(Shape, OverlappingCoplanarQuadMeetsTheFurnace) {
  expectFurnace(*solveFurnace(furnaceWithOverlappingQuad()), "overlapping quad");
}

// The bake says what it left out: the wall's part under the quad, in report.json's warnings.
TEST(Shape, OverlapIsNamedInTheBakesWarnings) {
  const std::filesystem::path gltf = test::gltfRoom(furnaceWithOverlappingQuad()).write("shape_overlap_warning");
  BakeOptions options;
  options.residual = 0.5;
  options.checkpoint_interval_s = 0.0;
  options.target_texels = 1u << 12;
  const BakeSummary summary = bake(gltf, gltf.parent_path() / "out", options);
  bool named = false;
  for (const std::string& w : summary.warnings) {
    std::printf("[ warning  ] %s\n", w.c_str());
    named = named || (w.rfind("coplanar overlap: 1 polygon(s)", 0) == 0 && w.find("(0 wholly)") != std::string::npos);
  }
  EXPECT_TRUE(named) << "no warning says that one polygon lies partly under another";
}

TEST(Shape, ZeroAreaAndRepeatedVertexTriangles) {
  // Triangles scene code (not the importer, which drops them) can hand the merge: three
  // collinear vertices, a vertex twice, all three at one point; on a wall and across its corner.
  Scene scene;
  const uint32_t m = addMaterial(scene, kRho, kLe);
  addClosedBox(scene, {0, 0, 0}, {1, 1, 1}, m);
  const auto add = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    Triangle t;
    t.p = {a, b, c};
    t.p_local = t.p;
    t.material = m;
    scene.triangles.push_back(t);
  };
  add({0, 0, 0}, {0.5, 0, 0.5}, {1, 0, 1});        // collinear, along the floor's diagonal
  add({0.2, 0, 0.2}, {0.2, 0, 0.2}, {0.7, 0, 0.3});  // a repeated vertex
  add({0.4, 0, 0.4}, {0.4, 0, 0.4}, {0.4, 0, 0.4});  // a point
  add({0, 0, 0}, {1, 0, 0}, {1, 0, 0});            // on the floor's edge (a room corner)
  scene.primitives[0].triangle_count = static_cast<uint32_t>(scene.triangles.size());
  const auto s = solveFurnace(std::move(scene));
  for (const Polygon& p : s->polygons) {
    ASSERT_TRUE(std::isfinite(p.area) && p.area > 0.0) << "a polygon of no area";
    ASSERT_TRUE(std::isfinite(p.normal.x) && std::isfinite(p.normal.y) && std::isfinite(p.normal.z));
  }
  expectFurnace(*s, "zero-area triangles");
}

// The ceiling wound the wrong way: it faces out of the box. What the solver does with it (the
// behaviour this case documents): a one-sided surface has no receiving back, so the inside
// sees the ceiling's back as black and unlit; the ceiling shines its light out into nothing and
// receives none. The box is then five furnace walls under a black lid: every point gets at least
// the direct emission of the five walls, π·Le·(1 − F_ceiling), and at most the closed box's value;
// at the middle of the floor F_ceiling = 4·F_corner(0.5, 0.5, 1) = 0.1998 (Howell B-3).
TEST(Shape, FaceWoundTheWrongWay) {
  Scene scene;
  const uint32_t m = addMaterial(scene, kRho, kLe);
  addBoxFaces(scene, {0, 0, 0}, {1, 1, 1}, m,
              [](Scene& sc, int face, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
                if (face == 1) addQuad(sc, a, d, c, b, 0);  // the ceiling, reversed
                else addQuad(sc, a, b, c, d, 0);
              });
  const auto s = solveFurnace(std::move(scene));
  const double f_ceiling = 4.0 * cornerFormFactor(0.5, 0.5, 1.0);
  const double lower = std::numbers::pi * kLe * (1.0 - f_ceiling), upper = test::furnaceLux(kLe, kRho);
  const double lux = s->luxAt({0.5, 0, 0.5}, {0, 1, 0});
  test::reportMeasured("floor middle under a reversed ceiling (bounds " + std::to_string(lower) + " to " +
                           std::to_string(upper) + ")",
                       lux, upper);
  ASSERT_TRUE(std::isfinite(lux));
  EXPECT_GE(lux, lower * 0.99);
  EXPECT_LE(lux, upper * 1.01);
  // Seen from inside, the reversed ceiling is black: at its middle it reads nothing and the
  // floor below it reads less than the furnace.
  EXPECT_LT(lux, 0.95 * upper);
  for (const BoxPoint& p : kPoints) {
    const double e = s->luxAt(p.x, p.n);
    ASSERT_TRUE(std::isfinite(e));
    EXPECT_GE(e, 0.0);
    EXPECT_LE(e, upper * 1.01) << p.x.x << "," << p.x.y << "," << p.x.z;
  }
  test::expectFiniteSolution(s->solver->solution());
  test::expectEnergyKept(s->stats);
}

// A dark closed box in the room's corner, its three walls on the room's walls (coincident,
// zero thickness) and three facing into the room (zero thickness too: an outward face for the
// room, an inward one for the box, at one place). Nothing inside it emits and no light reaches
// it, so inside it reads 0. The room is lit by a point light; its mean is the reference the
// leak is measured against.
std::unique_ptr<test::SolvedScene> solveRoomWithDarkBox() {
  Scene scene;
  const uint32_t wall = addMaterial(scene, 0.5);
  const uint32_t dark = addMaterial(scene, 0.5);
  addClosedBox(scene, {0, 0, 0}, {4, 3, 5}, wall);
  addClosedBox(scene, {0, 0, 0}, {1, 1, 1}, dark);  // inward: the dark box's inside
  // Its outside, facing the room: the x = 1, y = 1 and z = 1 faces wound outwards.
  addQuad(scene, {1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}, wall);  // x = 1, normal +x
  addQuad(scene, {0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}, wall);  // y = 1, normal +y
  addQuad(scene, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, wall);  // z = 1, normal +z
  scene.lights.push_back(test::pointLight({2.5, 2.5, 3}, 1000.0 / (4.0 * std::numbers::pi)));
  BakeOptions options;
  options.residual = 1e-2;  // the leak is there from the first bounces on: no need to converge further
  options.passes = 1;
  return test::solveScene(std::move(scene), options);
}

double darkBoxLeak(const test::SolvedScene& s) {
  double worst = 0.0;
  for (const BoxPoint& p : {BoxPoint{{0.5, 0.5, 0.5}, {0, 1, 0}}, BoxPoint{{0.5, 0.5, 0.5}, {0, -1, 0}},
                            BoxPoint{{0.5, 0.5, 0.5}, {-1, 0, 0}}, BoxPoint{{0.5, 0.5, 0.5}, {0, 0, -1}},
                            BoxPoint{{0.5, 0.001, 0.5}, {0, 1, 0}}, BoxPoint{{0.999, 0.5, 0.5}, {-1, 0, 0}}}) {
    const double lux = s.luxAt(p.x, p.n);
    EXPECT_TRUE(std::isfinite(lux));
    worst = std::max(worst, lux);
  }
  return worst;
}

// Finite, no light made, and 0 lux inside: the room's floor and walls run under the box's
// coincident faces and each overlap is the box's (the smaller polygon), so no element of the
// room lies inside the box. Before (hideCoplanarOverlaps), the room's elements straddling the
// box's walls carried light in: 0.45 lux at the worst point against 27.3 lux on the room's floor.
TEST(Shape, DarkBoxInTheRoomCornerReadsNothingInside) {
  const auto s = solveRoomWithDarkBox();
  test::expectFiniteSolution(s->solver->solution());
  test::expectEnergyKept(s->stats);
  const double room = s->luxAt({2.5, 0, 3}, {0, 1, 0});
  ASSERT_TRUE(std::isfinite(room));
  EXPECT_GT(room, 0.0);
  const double leak = darkBoxLeak(*s);
  test::reportMeasured("dark box inside (worst point), lux", leak, room);
  // A thousandth of the room's floor illuminance is the tolerance.
  EXPECT_LE(leak, 1e-3 * room);
}

}  // namespace
}  // namespace rad
