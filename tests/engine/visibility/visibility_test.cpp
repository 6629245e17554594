// The visibility components: hybrid must answer exactly what Embree answers; voxel is an
// approximation whose error is printed and bounded; shadow rays leave their own surfaces.
#include "engine/scene/polygon.h"
#include "engine/visibility/embree_scene.h"
#include "engine/visibility/visibility.h"
#include "engine/visibility/voxel_grid.h"
#include "tests/engine/scene_fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

namespace rad {
namespace {

// Thin wall: one double-sided quad in the plane x = x0 over y in [0, h], z in [z0, z1].
void addWallX(Scene& scene, double x0, double h, double z0, double z1, uint32_t m) {
  test::addQuad(scene, {x0, 0, z0}, {x0, 0, z1}, {x0, h, z1}, {x0, h, z0}, m);
}

// A room 10 × 4 × 8 m with boxes, a thin slab, zero-thickness walls and a tilted panel: large
// planes the grid can decide, corners and edges it cannot.
Scene boxesAndThinWalls() {
  Scene s;
  const uint32_t m = test::addMaterial(s, 0.5, 0.0, true);
  test::addClosedBox(s, {0, 0, 0}, {10, 4, 8}, m);
  test::addClosedBox(s, {1, 0, 1}, {2.5, 1.2, 2}, m);
  test::addClosedBox(s, {6.3, 0, 4.1}, {7.1, 2.7, 6.6}, m);
  test::addClosedBox(s, {3.05, 0.73, 5.2}, {4.4, 0.76, 7.3}, m);  // a 3 cm table top
  addWallX(s, 5.0, 3.1, 0.0, 3.7, m);                               // zero-thickness partition
  addWallX(s, 8.2, 4.0, 2.0, 8.0, m);
  // A panel tilted about two axes: its cells are never axis-aligned.
  test::addQuad(s, {2.0, 1.8, 3.0}, {3.6, 2.3, 3.4}, {3.3, 3.4, 4.9}, {1.7, 2.9, 4.5}, m);
  return s;
}

struct SurfacePoint {
  Vec3 x{0.0};
  Vec3 n{0.0};
};

// A uniformly random point on a random polygon, pushed `offset` off its front: a shadow-ray end.
SurfacePoint pointOnSurface(const Scene& s, const std::vector<Polygon>& polys, std::mt19937_64& rng, double offset) {
  std::uniform_int_distribution<size_t> pick(0, polys.size() - 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Polygon& p = polys[pick(rng)];
  const Triangle& t = s.triangles[p.triangles[std::uniform_int_distribution<size_t>(0, p.triangles.size() - 1)(rng)]];
  double a = u(rng), b = u(rng);
  if (a + b > 1.0) a = 1.0 - a, b = 1.0 - b;
  return {t.p[0] + a * (t.p[1] - t.p[0]) + b * (t.p[2] - t.p[0]) + offset * p.normal, p.normal};
}

struct Agreement {
  size_t queries = 0, mismatches = 0;
  size_t surface_queries = 0, surface_mismatches = 0;  // surface-to-surface segments
  size_t false_blocked = 0;                            // blocked where Embree sees clear
};

// Segments between surface points that face each other (the solver's queries: it culls the
// rest by facing) and between random points of the room's volume; `occluded` is compared with
// Embree's answer.
template <class Query>
Agreement compareWithEmbree(const Scene& s, const std::vector<Polygon>& polys, const EmbreeScene& embree,
                            Query&& occluded, size_t n) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> x(0.0, 10.0), y(0.0, 4.0), z(0.0, 8.0);
  Agreement a;
  for (size_t i = 0; i < n; ++i) {
    Vec3 p, q;
    if (i % 2 == 0) {
      SurfacePoint sp, sq;
      do {
        sp = pointOnSurface(s, polys, rng, embree.epsilon());
        sq = pointOnSurface(s, polys, rng, embree.epsilon());
      } while (glm::dot(sp.n, sq.x - sp.x) <= 1e-3 || glm::dot(sq.n, sp.x - sq.x) <= 1e-3);
      p = sp.x;
      q = sq.x;
    } else {
      p = {x(rng), y(rng), z(rng)};
      q = {x(rng), y(rng), z(rng)};
    }
    const bool answer = occluded(p, q), exact = embree.occluded(p, q);
    ++a.queries;
    a.mismatches += answer != exact ? 1 : 0;
    a.false_blocked += answer && !exact ? 1 : 0;
    a.surface_queries += i % 2 == 0 ? 1 : 0;
    a.surface_mismatches += i % 2 == 0 && answer != exact ? 1 : 0;
  }
  return a;
}

TEST(Visibility, HybridAgreesWithEmbreeOnEverySegment) {
  const Scene s = boxesAndThinWalls();
  const auto polys = mergeCoplanarTriangles(s);
  const EmbreeScene embree(s, polys);
  const auto hybrid = makeVisibility(VisibilityKind::hybrid, s, polys);
  const Agreement a = compareWithEmbree(s, polys, embree, [&](const Vec3& p, const Vec3& q) {
    return hybrid->occluded(p, q);
  }, 100000);
  const VisibilityReport r = hybrid->report();
  const double decided = static_cast<double>(r.grid_clear + r.grid_blocked) / static_cast<double>(r.shadow_queries);
  std::printf("hybrid: %zu mismatches in %zu segments; grid decided %.1f%% (%llu clear, %llu blocked), "
              "voxel %.3f m, %llu active voxels\n",
              a.mismatches, a.queries, 100.0 * decided, static_cast<unsigned long long>(r.grid_clear),
              static_cast<unsigned long long>(r.grid_blocked), r.voxel_size_m,
              static_cast<unsigned long long>(r.active_voxels));
  EXPECT_EQ(a.mismatches, 0u);
  EXPECT_EQ(r.shadow_queries, a.queries);
  // The point of the grid: it must decide a real share itself, both ways.
  EXPECT_GT(r.grid_clear, 0u);
  EXPECT_GT(r.grid_blocked, 0u);
  EXPECT_GT(decided, 0.2);
}

TEST(Visibility, HybridAgreesWithEmbreeAtCoarseAndFineCells) {
  const Scene s = boxesAndThinWalls();
  const auto polys = mergeCoplanarTriangles(s);
  const EmbreeScene embree(s, polys);
  for (const double h : {0.013, 0.37}) {
    const auto hybrid = makeVisibility(VisibilityKind::hybrid, s, polys, h);
    const Agreement a = compareWithEmbree(s, polys, embree, [&](const Vec3& p, const Vec3& q) {
      return hybrid->occluded(p, q);
    }, 20000);
    EXPECT_EQ(a.mismatches, 0u) << "voxel size " << h;
    EXPECT_NEAR(hybrid->report().voxel_size_m, h, 0.0);
  }
}

TEST(Visibility, VoxelMismatchRateIsBounded) {
  const Scene s = boxesAndThinWalls();
  const auto polys = mergeCoplanarTriangles(s);
  const EmbreeScene embree(s, polys);
  const auto voxel = makeVisibility(VisibilityKind::voxel, s, polys);
  const Agreement a = compareWithEmbree(s, polys, embree, [&](const Vec3& p, const Vec3& q) {
    return voxel->occluded(p, q);
  }, 100000);
  const double rate = static_cast<double>(a.mismatches) / static_cast<double>(a.queries);
  std::printf("voxel: %zu mismatches in %zu segments (%.2f%%; %zu of them falsely blocked; %zu in the %zu "
              "facing surface-to-surface segments), voxel %.3f m\n",
              a.mismatches, a.queries, 100.0 * rate, a.false_blocked, a.surface_mismatches, a.surface_queries,
              voxel->report().voxel_size_m);
  EXPECT_LT(rate, 0.05);
  // Between facing surfaces, where corners and polygon edges cut cells, it is worse.
  EXPECT_LT(static_cast<double>(a.surface_mismatches) / static_cast<double>(a.surface_queries), 0.10);
}

// Segments from points just off a floor to points in the empty space above: nothing lies between,
// so every one is clear; above a slab every one is blocked.
TEST(Visibility, ShadowRaysLeaveTheirOwnSurface) {
  Scene s;
  const uint32_t m = test::addMaterial(s, 0.5);
  test::addQuad(s, {0, 0, 0}, {0, 0, 4}, {4, 0, 4}, {4, 0, 0}, m);               // floor, normal +y
  test::addQuad(s, {1.5, 1, 1.5}, {2.5, 1, 1.5}, {2.5, 1, 2.5}, {1.5, 1, 2.5}, m);  // slab over the centre, facing down
  const auto polys = mergeCoplanarTriangles(s);
  for (const auto kind : {VisibilityKind::embree, VisibilityKind::hybrid, VisibilityKind::voxel}) {
    const auto vis = makeVisibility(kind, s, polys);
    const double min_elevation = 2.0;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    size_t wrong_clear = 0, wrong_blocked = 0, n = 0;
    for (int i = 0; i < 2000; ++i) {
      // Any azimuth, ending below y = 0.95 and at most 2 m away horizontally: the slab at
      // y = 1 is never reached.
      const Vec3 from(0.2 + 3.6 * u(rng), vis->epsilon(), 0.2 + 3.6 * u(rng));
      const double elevation = (min_elevation + (80.0 - min_elevation) * u(rng)) * std::numbers::pi / 180.0;
      const double azimuth = 2.0 * std::numbers::pi * u(rng);
      const Vec3 dir(std::cos(elevation) * std::cos(azimuth), std::sin(elevation), std::cos(elevation) * std::sin(azimuth));
      const double length = std::min(0.95 / dir.y, 2.0 / std::cos(elevation));
      const Vec3 to = from + length * dir;
      if (to.x < 0.0 || to.x > 4.0 || to.z < 0.0 || to.z > 4.0) continue;  // keep over the floor
      ++n;
      wrong_blocked += vis->occluded(from, to) ? 1 : 0;
      // Straight up under the slab's middle: through the slab.
      const Vec3 under(1.6 + 0.8 * u(rng), vis->epsilon(), 1.6 + 0.8 * u(rng));
      wrong_clear += vis->occluded(under, under + Vec3(0, 2, 0)) ? 0 : 1;
    }
    ASSERT_GT(n, 500u);
    EXPECT_EQ(wrong_blocked, 0u) << "component " << static_cast<int>(kind);
    EXPECT_EQ(wrong_clear, 0u) << "component " << static_cast<int>(kind);
  }
}

TEST(Visibility, EmbreeComponentBuildsNoGrid) {
  const Scene s = boxesAndThinWalls();
  const auto polys = mergeCoplanarTriangles(s);
  const auto vis = makeVisibility(VisibilityKind::embree, s, polys);
  EXPECT_FALSE(vis->report().has_grid);
  EXPECT_EQ(vis->report().component, "embree");
  EXPECT_TRUE(vis->occluded({0.5, 0.5, 0.5}, {9.5, 0.5, 0.5}));   // through the partition at x = 5
  EXPECT_FALSE(vis->occluded({0.5, 3.5, 0.5}, {9.5, 3.5, 0.5}));  // over it (3.1 m high)
}

TEST(Visibility, DirectionalQueryReachesOutOfTheScene) {
  Scene s;
  const uint32_t m = test::addMaterial(s, 0.5);
  test::addQuad(s, {0, 0, 0}, {0, 0, 4}, {4, 0, 4}, {4, 0, 0}, m);
  test::addQuad(s, {1, 2, 1}, {3, 2, 1}, {3, 2, 3}, {1, 2, 3}, m);
  const auto polys = mergeCoplanarTriangles(s);
  for (const auto kind : {VisibilityKind::embree, VisibilityKind::hybrid, VisibilityKind::voxel}) {
    const auto vis = makeVisibility(kind, s, polys);
    EXPECT_TRUE(vis->occludedToward({2, 0.01, 2}, {0, 1, 0}));
    EXPECT_FALSE(vis->occludedToward({0.3, 0.01, 0.3}, {0, 1, 0}));
  }
}

TEST(Visibility, BadVoxelSizeIsRefused) {
  const Scene s = boxesAndThinWalls();
  const auto polys = mergeCoplanarTriangles(s);
  EXPECT_THROW(VoxelGrid(s, polys, -1.0, 1e-4), InputError);
  EXPECT_THROW(VoxelGrid(s, polys, 1e-5, 1e-4), InputError);  // 10^12 cells
}

}  // namespace
}  // namespace rad
