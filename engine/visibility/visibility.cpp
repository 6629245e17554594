#include "engine/visibility/visibility.h"

#include "engine/core/thread_counters.h"
#include "engine/visibility/embree_scene.h"
#include "engine/visibility/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rad {
namespace {

// The grid's part of a report: its size and what it decided.
VisibilityReport gridReport(const char* component, const VoxelGrid& grid, uint64_t clear, uint64_t blocked) {
  VisibilityReport r;
  r.component = component;
  r.has_grid = true;
  r.voxel_size_m = grid.voxelSize();
  r.active_voxels = grid.activeVoxels();
  r.grid_bytes = grid.memoryBytes();
  r.grid_clear = clear;
  r.grid_blocked = blocked;
  return r;
}

// The grid alone, the counterpart of the seed's z-buffer: no ray is cast for a shadow query. Wrong
// where a polygon's edge cuts a cell (the cell blocks as if the polygon filled it) and in corners
// next to the ends (skipped).
class VoxelVisibility final : public Visibility {
 public:
  VoxelVisibility(const Scene& scene, const std::vector<Polygon>& polygons, double voxel_size)
      : embree_(scene, polygons),
        grid_(scene, polygons, voxel_size, embree_.epsilon()),
        skip_(std::sqrt(3.0) * voxel_size) {}

  bool occluded(const Vec3& a, const Vec3& b) const override {
    counts_.add(kQueries);
    const bool blocked = grid_.estimateBlocked(a, b, skip_);
    counts_.add(blocked ? kBlocked : kClear);
    return blocked;
  }
  std::optional<RayHit> intersect(const Vec3& origin, const Vec3& direction, double tnear,
                                  double tfar) const override {
    return embree_.intersect(origin, direction, tnear, tfar);
  }
  double epsilon() const override { return embree_.epsilon(); }
  double farDistance() const override { return embree_.farDistance(); }
  uint64_t raysCast() const override { return counts_.total(kQueries) + embree_.raysCast(); }
  VisibilityReport report() const override {
    VisibilityReport r = gridReport("voxel", grid_, counts_.total(kClear), counts_.total(kBlocked));
    r.shadow_queries = counts_.total(kQueries);
    r.embree_rays = embree_.raysCast();
    return r;
  }

 private:
  EmbreeScene embree_;  // first hits only
  VoxelGrid grid_;
  double skip_;
  enum Counter { kQueries, kClear, kBlocked };
  ThreadCounters<3> counts_;
};

// The grid answers what it is sure of, Embree the rest: the answers are Embree's.
class HybridVisibility final : public Visibility {
 public:
  HybridVisibility(const Scene& scene, const std::vector<Polygon>& polygons, double voxel_size)
      : embree_(scene, polygons), grid_(scene, polygons, voxel_size, embree_.epsilon()) {}

  bool occluded(const Vec3& a, const Vec3& b) const override {
    switch (grid_.classify(a, b)) {
      case VoxelGrid::Verdict::clear:
        counts_.add(kClear);
        return false;
      case VoxelGrid::Verdict::blocked:
        counts_.add(kBlocked);
        return true;
      case VoxelGrid::Verdict::uncertain:
        break;
    }
    return embree_.occluded(a, b);
  }
  std::optional<RayHit> intersect(const Vec3& origin, const Vec3& direction, double tnear,
                                  double tfar) const override {
    return embree_.intersect(origin, direction, tnear, tfar);
  }
  double epsilon() const override { return embree_.epsilon(); }
  double farDistance() const override { return embree_.farDistance(); }
  uint64_t raysCast() const override {
    return counts_.total(kClear) + counts_.total(kBlocked) + embree_.raysCast();
  }
  VisibilityReport report() const override {
    const VisibilityReport e = embree_.report();
    VisibilityReport r = gridReport("hybrid", grid_, counts_.total(kClear), counts_.total(kBlocked));
    r.shadow_queries = r.grid_clear + r.grid_blocked + e.shadow_queries;
    r.embree_rays = e.embree_rays;
    return r;
  }

 private:
  EmbreeScene embree_;
  VoxelGrid grid_;
  enum Counter { kClear, kBlocked };
  ThreadCounters<2> counts_;
};

}  // namespace

double defaultVoxelSize(const Scene& scene) {
  Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const auto& t : scene.triangles)
    for (const auto& p : t.p) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  const double diagonal = scene.diagonal();
  if (!(diagonal > 0.0)) return 1.0;
  const Vec3 extent = hi - lo;
  const double budget = std::ldexp(1.0, 27);
  return std::max(diagonal / 256.0, std::cbrt(extent.x * extent.y * extent.z / budget));
}

std::unique_ptr<Visibility> makeVisibility(VisibilityKind kind, const Scene& scene,
                                           const std::vector<Polygon>& polygons, double voxel_size) {
  const double h = voxel_size > 0.0 ? voxel_size : defaultVoxelSize(scene);
  switch (kind) {
    case VisibilityKind::voxel:
      return std::make_unique<VoxelVisibility>(scene, polygons, h);
    case VisibilityKind::hybrid:
      return std::make_unique<HybridVisibility>(scene, polygons, h);
    case VisibilityKind::embree:
      break;
  }
  return std::make_unique<EmbreeScene>(scene, polygons);
}

}  // namespace rad
