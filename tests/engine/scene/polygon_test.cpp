// engine/scene/polygon.cpp: mergeCoplanarTriangles, hideCoplanarOverlaps and Frame::local;
// engine/kernel/clip.cpp: the convex difference they use.
#include "engine/kernel/clip.h"
#include "engine/scene/gltf_import.h"
#include "engine/scene/polygon.h"
#include "engine/mesh/hierarchy.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace rad {
namespace {

// Places 2D points of the plane z = 0 into world space.
struct Placement {
  Vec3 origin{0.0};
  Vec3 e1{1, 0, 0}, e2{0, 1, 0};
  Vec3 operator()(double x, double y) const { return origin + x * e1 + y * e2; }
};

void addTriangle(Scene& s, const Vec3& a, const Vec3& b, const Vec3& c, uint32_t material = 0) {
  Triangle t;
  t.p = {a, b, c};
  t.p_local = t.p;
  t.material = material;
  s.triangles.push_back(t);
}

// The axis-aligned square [x, x+1]×[y, y+1] as two counter-clockwise triangles.
void addSquare(Scene& s, const Placement& at, double x, double y, uint32_t material = 0) {
  addTriangle(s, at(x, y), at(x + 1, y), at(x + 1, y + 1), material);
  addTriangle(s, at(x, y), at(x + 1, y + 1), at(x, y + 1), material);
}

Scene emptyScene(int materials = 2) {
  Scene s;
  s.materials.resize(static_cast<size_t>(materials));
  return s;
}

// Properties every merge must have, whatever the scene.
void expectWellFormed(const Scene& scene, const std::vector<Polygon>& polygons) {
  size_t covered = 0;
  uint32_t previousFirst = 0;
  for (size_t i = 0; i < polygons.size(); ++i) {
    const Polygon& p = polygons[i];
    SCOPED_TRACE("polygon " + std::to_string(i));
    ASSERT_FALSE(p.triangles.empty());
    if (i > 0) {
      EXPECT_GT(p.triangles.front(), previousFirst) << "sorted by smallest triangle";
    }
    previousFirst = p.triangles.front();
    covered += p.triangles.size();
    ASSERT_EQ(p.local_tris.size(), p.triangles.size());
    EXPECT_GT(glm::dot(p.frame.normal(), p.normal), 1.0 - 1e-9) << "u × v along the front normal";
    EXPECT_GE(p.frame.area(), p.area * (1.0 - 1e-9)) << "the frame contains the polygon";
    double area = 0.0;
    for (size_t k = 0; k < p.triangles.size(); ++k) {
      const Triangle& t = scene.triangles[p.triangles[k]];
      EXPECT_EQ(t.material, p.material);
      area += t.area();
      for (int c = 0; c < 3; ++c) {
        const Vec2 st = p.local_tris[k][static_cast<size_t>(c)];
        EXPECT_GE(st.x, -1e-9);
        EXPECT_LE(st.x, 1.0 + 1e-9);
        EXPECT_GE(st.y, -1e-9);
        EXPECT_LE(st.y, 1.0 + 1e-9);
        const Vec3 back = p.frame.point(st.x, st.y);
        EXPECT_LT(glm::length(back - t.p[static_cast<size_t>(c)]), 1e-9 * std::sqrt(p.frame.area()) + 1e-12);
        EXPECT_NEAR(glm::dot(p.normal, t.p[static_cast<size_t>(c)]), p.plane_d, 1e-9);
      }
    }
    EXPECT_NEAR(p.area, area, 1e-12 * area);
  }
  EXPECT_EQ(covered, scene.triangles.size()) << "every triangle in exactly one polygon";
}

// Signed area of a loop in the polygon's frame: positive counter-clockwise from the front.
double signedArea(const Polygon& p, const std::vector<Vec3>& loop) {
  double twice = 0.0;
  for (size_t i = 0; i < loop.size(); ++i) {
    const Vec2 a = p.frame.local(loop[i]), b = p.frame.local(loop[(i + 1) % loop.size()]);
    twice += a.x * b.y - a.y * b.x;
  }
  return 0.5 * twice * p.frame.area();
}

// Loop vertices where the boundary turns (not on a straight run).
int corners(const std::vector<Vec3>& loop) {
  int n = 0;
  for (size_t i = 0; i < loop.size(); ++i) {
    const Vec3 a = loop[(i + loop.size() - 1) % loop.size()], b = loop[i], c = loop[(i + 1) % loop.size()];
    if (glm::length(glm::cross(b - a, c - b)) > 1e-9) ++n;
  }
  return n;
}

TEST(Polygon, FrameLocalInvertsPoint) {
  Frame f;
  f.origin = {1, 2, 3};
  f.u = {2, 0, 0};
  f.v = {1, 3, 0};  // a true parallelogram
  const Vec2 st = f.local(f.point(0.25, 0.75) + Vec3(0, 0, 5));  // off-plane points project
  EXPECT_NEAR(st.x, 0.25, 1e-14);
  EXPECT_NEAR(st.y, 0.75, 1e-14);
}

TEST(Polygon, RotatedSquareInATiltedPlaneGetsAUnitFrame) {
  // The plane through (3, −2, 7) tilted about two axes; the square turned 30° inside it,
  // so no axis-aligned box would be minimal (that one would have area (cos30+sin30)² ≈ 1.87).
  const Vec3 n = glm::normalize(Vec3(1, 2, 3));
  const Vec3 a = glm::normalize(glm::cross(n, Vec3(0, 0, 1)));
  const Vec3 b = glm::cross(n, a);
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  const Placement at{{3, -2, 7}, c * a + s * b, -s * a + c * b};
  Scene scene = emptyScene();
  addSquare(scene, at, 0, 0);
  const auto polygons = mergeCoplanarTriangles(scene);
  ASSERT_EQ(polygons.size(), 1u);
  const Polygon& p = polygons[0];
  EXPECT_NEAR(p.area, 1.0, 1e-12);
  EXPECT_NEAR(p.frame.area(), 1.0, 1e-6);
  EXPECT_NEAR(glm::dot(p.normal, glm::cross(a, b)), 1.0, 1e-12);
  ASSERT_EQ(p.loops.size(), 1u);
  EXPECT_EQ(p.loops[0].size(), 4u);
  EXPECT_NEAR(signedArea(p, p.loops[0]), 1.0, 1e-6);
  expectWellFormed(scene, polygons);
}

TEST(Polygon, TriangulatedInputKeepsEveryTriangleAsItsOwnPolygon) {
  Scene scene = emptyScene();
  const Placement at;
  addSquare(scene, at, 0, 0);
  addSquare(scene, at, 1, 0);
  MergeOptions triangles;
  triangles.merge = false;
  const auto polygons = mergeCoplanarTriangles(scene, triangles);
  ASSERT_EQ(polygons.size(), scene.triangles.size());
  double area = 0.0;
  for (size_t i = 0; i < polygons.size(); ++i) {
    ASSERT_EQ(polygons[i].triangles.size(), 1u);
    EXPECT_EQ(polygons[i].triangles[0], i);
    EXPECT_NEAR(polygons[i].area, scene.triangles[i].area(), 1e-12);
    area += polygons[i].area;
  }
  EXPECT_NEAR(area, 2.0, 1e-12);
  expectWellFormed(scene, polygons);
}

// Scene code can hand the merge triangles of no area (the importer drops them): collinear
// vertices, a repeated vertex. Their normal is 0/0; they must join no polygon (nor seed one
// with a NaN plane), in either mode, and leave the real square as it is.
TEST(Polygon, ZeroAreaTrianglesAreSkipped) {
  for (const bool merge : {true, false}) {
    Scene scene = emptyScene();
    const Placement at;
    addTriangle(scene, at(0, 0), at(0.5, 0.5), at(1, 1));  // collinear, on the square's diagonal
    addSquare(scene, at, 0, 0);
    addTriangle(scene, at(0.2, 0.2), at(0.2, 0.2), at(0.7, 0.3));  // a repeated vertex
    addTriangle(scene, at(1, 0), at(1, 0), at(1, 0));              // a point, on a corner
    MergeOptions options;
    options.merge = merge;
    const auto polygons = mergeCoplanarTriangles(scene, options);
    ASSERT_EQ(polygons.size(), merge ? 1u : 2u) << "merge " << merge;
    double area = 0.0;
    for (const Polygon& p : polygons) {
      EXPECT_TRUE(std::isfinite(p.normal.x) && std::isfinite(p.normal.y) && std::isfinite(p.normal.z));
      EXPECT_TRUE(std::isfinite(p.plane_d));
      for (const uint32_t t : p.triangles) EXPECT_TRUE(t == 1 || t == 2) << "triangle " << t << " has no area";
      area += p.area;
    }
    EXPECT_NEAR(area, 1.0, 1e-12);
  }
}

TEST(Polygon, LShapeIsOneConcavePolygon) {
  Scene scene = emptyScene();
  const Placement at;
  addSquare(scene, at, 0, 0);
  addSquare(scene, at, 1, 0);
  addSquare(scene, at, 0, 1);
  const auto polygons = mergeCoplanarTriangles(scene);
  ASSERT_EQ(polygons.size(), 1u);
  const Polygon& p = polygons[0];
  EXPECT_NEAR(p.area, 3.0, 1e-12);
  EXPECT_NEAR(p.frame.area(), 4.0, 1e-6);  // the 2×2 box: no rectangle is smaller
  ASSERT_EQ(p.loops.size(), 1u);
  EXPECT_EQ(p.loops[0].size(), 8u);  // the boundary keeps the grid's vertices
  EXPECT_EQ(corners(p.loops[0]), 6);
  EXPECT_NEAR(signedArea(p, p.loops[0]), 3.0, 1e-6);
  expectWellFormed(scene, polygons);
}

TEST(Polygon, SquareWithAHoleHasTwoLoops) {
  Scene scene = emptyScene();
  const Placement at{{0, 0, 2}, {0, 1, 0}, {0, 0, 1}};  // in the plane x = 0, facing +X
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x)
      if (x != 1 || y != 1) addSquare(scene, at, x, y);
  const auto polygons = mergeCoplanarTriangles(scene);
  ASSERT_EQ(polygons.size(), 1u);
  const Polygon& p = polygons[0];
  EXPECT_NEAR(p.area, 9.0 - 1.0, 1e-12);
  EXPECT_NEAR(p.frame.area(), 9.0, 1e-6);
  ASSERT_EQ(p.loops.size(), 2u);
  std::vector<double> areas = {signedArea(p, p.loops[0]), signedArea(p, p.loops[1])};
  std::sort(areas.begin(), areas.end());
  EXPECT_NEAR(areas[0], -1.0, 1e-6);  // the hole runs clockwise
  EXPECT_NEAR(areas[1], 9.0, 1e-6);   // the outer loop counter-clockwise
  expectWellFormed(scene, polygons);
}

TEST(Polygon, MaterialsAndFacingsStayApart) {
  Scene scene = emptyScene();
  const Placement at;
  addSquare(scene, at, 0, 0, 0);
  addSquare(scene, at, 1, 0, 1);  // coplanar neighbour of another material
  // The back face of the first square: same plane and edges, opposite normal.
  addTriangle(scene, at(0, 0), at(1, 1), at(1, 0), 0);
  const auto polygons = mergeCoplanarTriangles(scene);
  ASSERT_EQ(polygons.size(), 3u);
  EXPECT_EQ(polygons[0].triangles, (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(polygons[1].material, 1u);
  EXPECT_NEAR(polygons[2].normal.z, -1.0, 1e-12);
  expectWellFormed(scene, polygons);
}

TEST(Polygon, CubeHasSixFaces) {
  Scene scene = emptyScene();
  // Each face seen from outside: origin corner and two edges with e1 × e2 outward.
  const Placement faces[] = {
      {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}},  // z = 0, facing −Z
      {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  // z = 1, +Z
      {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}},  // y = 0, −Y
      {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}},  // y = 1, +Y
      {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}},  // x = 0, −X
      {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},  // x = 1, +X
  };
  for (const Placement& f : faces) addSquare(scene, f, 0, 0);
  const auto polygons = mergeCoplanarTriangles(scene);
  ASSERT_EQ(polygons.size(), 6u);
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(polygons[i].area, 1.0, 1e-12);
    EXPECT_NEAR(glm::dot(polygons[i].normal, glm::cross(faces[i].e1, faces[i].e2)), 1.0, 1e-12);
    EXPECT_NEAR(polygons[i].frame.area(), 1.0, 1e-6);
  }
  expectWellFormed(scene, polygons);
}

TEST(Polygon, GentlyCurvedStripDoesNotChainIntoOnePolygon) {
  // 200 quads, each turned 1 mrad from the last: every neighbour pair is within the angle
  // tolerance (1 − cos 1 mrad = 5e-7), but the strip bends 0.2 rad overall.
  Scene scene = emptyScene();
  Vec3 p(0.0);
  double angle = 0.0;
  for (int i = 0; i < 200; ++i) {
    const Vec3 step(std::cos(angle) * 0.05, 0.0, std::sin(angle) * 0.05);
    const Vec3 q = p + step;
    addTriangle(scene, p, q, q + Vec3(0, 1, 0));
    addTriangle(scene, p, q + Vec3(0, 1, 0), p + Vec3(0, 1, 0));
    p = q;
    angle += 1e-3;
  }
  const auto polygons = mergeCoplanarTriangles(scene);
  EXPECT_GT(polygons.size(), 20u);
  expectWellFormed(scene, polygons);
}

TEST(Polygon, WeldsAcrossAQuantisationBoundary) {
  // Two triangles of one square whose shared edge sits on a weld-cell boundary, one copy
  // a hundredth of the tolerance on each side: rounding to cells would split them.
  Scene probe = emptyScene();
  addSquare(probe, Placement{}, 0, 0);
  const MergeOptions options;
  const double cell = options.distance_tolerance * probe.diagonal();
  const double x = std::round(0.5 / cell) * cell;
  Scene scene = emptyScene();
  const Vec3 lo(x - 0.01 * cell, 0, 0), hi(x + 0.01 * cell, 0, 0);
  addTriangle(scene, {0, 0, 0}, lo, {0, 1, 0});
  addTriangle(scene, {0, 1, 0}, hi, {1, 1, 0});  // shares the edge (x, 0)–(0, 1)
  addTriangle(scene, hi, {1, 0, 0}, {1, 1, 0});
  const auto polygons = mergeCoplanarTriangles(scene, options);
  ASSERT_EQ(polygons.size(), 1u);
  EXPECT_EQ(polygons[0].loops.size(), 1u);
  expectWellFormed(scene, polygons);
}

TEST(Polygon, ClassroomMergesIntoAtMostItsRectangles) {
  const Scene scene = loadGltf(test::testData() / "scenes" / "classroom.glb");
  OverlapStats overlaps;
  const auto polygons = mergeCoplanarTriangles(scene, {}, &overlaps);
  std::cout << "[ classroom ] " << scene.triangles.size() << " triangles -> " << polygons.size() << " polygons ("
            << overlaps.trimmed << " partly and " << overlaps.removed << " wholly under coplanar ones)\n";
  EXPECT_LE(polygons.size(), 3138u);
  EXPECT_GT(polygons.size(), 100u);
  expectWellFormed(scene, polygons);
}


// ---------------------------------------------------------------------------------------
// Coplanar overlaps (hideCoplanarOverlaps).

// Area of a polygon's surface in world units: its visible parts when something lies over it.
double surfaceArea(const Polygon& p) { return piecesArea(polygonPieces(p)) * p.frame.area(); }

// Whether the world point x (on p's plane) lies in p's surface, as the hierarchy sees it.
bool inSurface(const Polygon& p, const Vec3& x) { return insidePieces(polygonPieces(p), p.frame.local(x)); }

TEST(Clip, SubtractConvexCoversExactlyTheDifference) {
  const Polygon2 a = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const Polygon2 b = {{0.5, 0.5}, {1.5, 0.5}, {1.5, 1.5}, {0.5, 1.5}};
  const Polygon2 b_clockwise = {{0.5, 0.5}, {0.5, 1.5}, {1.5, 1.5}, {1.5, 0.5}};
  for (const Polygon2& hole : {b, b_clockwise}) {
    const auto pieces = subtractConvex(a, hole);
    double area = 0.0;
    for (const auto& piece : pieces) area += std::abs(rad::signedArea(piece));
    EXPECT_NEAR(area, 4.0 - 1.0, 1e-12);
    // Every point of a lies in exactly one piece, unless it lies in b (then in none).
    for (double x = 0.013; x < 2.0; x += 0.0731)
      for (double y = 0.007; y < 2.0; y += 0.0693) {
        int in = 0;
        for (const auto& piece : pieces) in += insidePieces({piece}, Vec2(x, y)) ? 1 : 0;
        const bool in_b = x > 0.5 && x < 1.5 && y > 0.5 && y < 1.5;
        EXPECT_EQ(in, in_b ? 0 : 1) << x << "," << y;
      }
  }
  EXPECT_NEAR(overlapArea(a, b), 1.0, 1e-12);
  EXPECT_TRUE(subtractConvex(b, a).empty()) << "a covers b";
  const Polygon2 far = {{5, 5}, {6, 5}, {6, 6}};
  EXPECT_EQ(overlapArea(a, far), 0.0);
  double left = 0.0;
  for (const auto& piece : subtractConvex(a, far)) left += std::abs(rad::signedArea(piece));
  EXPECT_NEAR(left, 4.0, 1e-12) << "nothing taken where they do not meet";
  // Edges of b along edges of a: what is left is the other half, and no sliver of no area.
  const Polygon2 half = {{0, 0}, {1, 0}, {1, 2}, {0, 2}};
  const auto rest = subtractConvex(a, half, 1e-12);
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_NEAR(std::abs(rad::signedArea(rest[0])), 2.0, 1e-12);
}

// A 4 x 4 floor with a 1 x 1 rug of another material on it (coplanar, facing the same way), a
// mat 1 mm above it, a square facing down at the floor's place and a neighbouring tile that
// only touches it along an edge.
TEST(Polygon, SmallerCoplanarPolygonTakesTheOverlap) {
  Scene scene = emptyScene(3);
  const Placement at;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) addSquare(scene, at, x, y, 0);
  addSquare(scene, at, 1.5, 1.25, 1);                                  // the rug
  addSquare(scene, Placement{{0, 0, 1e-3}, {1, 0, 0}, {0, 1, 0}}, 0.2, 2.5, 2);  // the mat, 1 mm up
  addTriangle(scene, at(0, 0), at(1, 1), at(1, 0), 2);                 // facing down
  addTriangle(scene, at(0, 0), at(0, 1), at(1, 1), 2);
  addSquare(scene, at, 4, 0, 2);                                       // the tile beside it
  OverlapStats stats;
  const auto polygons = mergeCoplanarTriangles(scene, {}, &stats);
  ASSERT_EQ(polygons.size(), 5u);
  EXPECT_EQ(stats.trimmed, 1u);
  EXPECT_EQ(stats.removed, 0u);
  const Polygon& floor = polygons[0];
  EXPECT_NEAR(floor.area, 16.0 - 1.0, 1e-9);
  EXPECT_NEAR(surfaceArea(floor), 15.0, 1e-9);
  EXPECT_EQ(floor.hidden_by, (std::vector<uint32_t>{1}));
  EXPECT_FALSE(inSurface(floor, at(2.0, 1.75))) << "under the rug";
  EXPECT_TRUE(inSurface(floor, at(1.4, 1.75))) << "beside the rug";
  EXPECT_TRUE(inSurface(floor, at(0.7, 2.9))) << "under the mat, 1 mm below it";
  EXPECT_TRUE(inSurface(floor, at(0.3, 0.5))) << "behind the face turned down";
  for (size_t i = 1; i < polygons.size(); ++i) {
    EXPECT_TRUE(polygons[i].visible_parts.empty()) << i;
    EXPECT_NEAR(polygons[i].area, 1.0, 1e-12) << i;
  }
}

// Two squares of one size half over each other: the earlier keeps the overlap. A third, wholly
// under a smaller one, is removed, and the polygon both lie over names the one that is left.
TEST(Polygon, EqualOverlapGoesToTheEarlierAndCoveredPolygonsGo) {
  Scene scene = emptyScene(4);
  const Placement at;
  addSquare(scene, at, 0, 0, 0);
  addSquare(scene, at, 0.5, 0, 1);
  OverlapStats stats;
  auto polygons = mergeCoplanarTriangles(scene, {}, &stats);
  ASSERT_EQ(polygons.size(), 2u);
  EXPECT_NEAR(polygons[0].area, 1.0, 1e-12);
  EXPECT_NEAR(polygons[1].area, 0.5, 1e-9);
  EXPECT_FALSE(inSurface(polygons[1], at(0.75, 0.5)));
  EXPECT_TRUE(inSurface(polygons[1], at(1.25, 0.5)));

  Scene nested = emptyScene(4);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x) addSquare(nested, at, x, y, 0);     // 3 x 3
  addSquare(nested, at, 1, 1, 1);                                    // 1 x 1 on its middle
  addTriangle(nested, at(1.2, 1.1), at(1.9, 1.1), at(1.9, 1.8), 2);  // on the 1 x 1
  addTriangle(nested, at(1.2, 1.1), at(1.9, 1.1), at(1.9, 1.8), 3);  // that triangle again
  polygons = mergeCoplanarTriangles(nested, {}, &stats);
  EXPECT_EQ(stats.removed, 1u) << "the repeated triangle";
  EXPECT_EQ(stats.trimmed, 2u);
  ASSERT_EQ(polygons.size(), 3u);
  EXPECT_NEAR(polygons[0].area, 9.0 - 1.0, 1e-9);
  EXPECT_EQ(polygons[0].hidden_by, (std::vector<uint32_t>{1, 2}));
  EXPECT_NEAR(polygons[1].area, 1.0 - 0.245, 1e-9);
  EXPECT_EQ(polygons[1].hidden_by, (std::vector<uint32_t>{2}));
  EXPECT_NEAR(polygons[2].area, 0.245, 1e-12);
}

}  // namespace
}  // namespace rad
