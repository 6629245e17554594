#pragma once
// The visibility component of a bake: shadow-ray queries between two points and from a point
// towards a direction, answered by exact Embree rays, by an OpenVDB voxel grid, or by both.
// First-hit queries (link discovery, the preview) are Embree's in every component: a voxel grid
// knows which cells are occupied, not which polygon a ray meets first.
#include "engine/core/types.h"
#include "engine/options.h"
#include "engine/scene/polygon.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace rad {

struct RayHit {
  uint32_t polygon = 0;
  bool back = false;  // the ray arrived on the polygon's back side
  double t = 0.0;
  Vec3 point{0.0};
};

// What a component is and what it did, for report.json's plan.
struct VisibilityReport {
  std::string component;  // "embree", "voxel" or "hybrid"
  bool has_grid = false;
  double voxel_size_m = 0.0;
  uint64_t active_voxels = 0;
  uint64_t grid_bytes = 0;
  uint64_t shadow_queries = 0;   // occluded() calls
  uint64_t grid_clear = 0;       // shadow queries the grid answered "clear"
  uint64_t grid_blocked = 0;     // ... and "blocked"
  uint64_t embree_rays = 0;      // Embree rays of every kind (shadow and first-hit)
};

class Visibility {
 public:
  virtual ~Visibility() = default;
  // True when the open segment between a and b is blocked. Thread-safe.
  virtual bool occluded(const Vec3& a, const Vec3& b) const = 0;
  // True when the ray from `from` along the unit `direction` is blocked before it leaves the scene.
  bool occludedToward(const Vec3& from, const Vec3& direction) const {
    return occluded(from, from + farDistance() * direction);
  }
  // Nearest hit along origin + t·direction (direction unit) for t in (tnear, tfar): Embree's.
  virtual std::optional<RayHit> intersect(const Vec3& origin, const Vec3& direction, double tnear,
                                          double tfar) const = 0;
  // Distance used to keep shadow-ray ends off their own surfaces.
  virtual double epsilon() const = 0;
  // Far enough to leave the scene: the end of a ray towards a directional light.
  virtual double farDistance() const = 0;
  // Queries answered, shadow and first-hit.
  virtual uint64_t raysCast() const = 0;
  virtual VisibilityReport report() const = 0;
};

// The component `kind` over the merged polygons. voxel_size (metres) is the grid's cell edge for
// voxel and hybrid; 0 picks one from the scene (defaultVoxelSize).
std::unique_ptr<Visibility> makeVisibility(VisibilityKind kind, const Scene& scene,
                                           const std::vector<Polygon>& polygons, double voxel_size = 0.0);

// The cell edge picked when none is given: the scene diagonal over 256, but coarse enough that the
// scene's bounding box holds at most 2^27 cells.
double defaultVoxelSize(const Scene& scene);

}  // namespace rad
