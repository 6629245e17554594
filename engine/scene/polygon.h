#pragma once
// Planar polygons (concave, with holes) merged from coplanar triangles, and the 2D frame
// on which each polygon's radiosity function lives.
#include "engine/core/types.h"
#include "engine/scene/scene.h"

#include <vector>

namespace rad {

// A parallelogram frame: x(s, t) = origin + s·u + t·v for s, t in [0, 1]. u × v points
// along the polygon's front normal.
struct Frame {
  Vec3 origin{0.0};
  Vec3 u{1.0, 0.0, 0.0};
  Vec3 v{0.0, 1.0, 0.0};

  Vec3 point(double s, double t) const { return origin + s * u + t * v; }
  Vec3 normal() const { return glm::normalize(glm::cross(u, v)); }
  double area() const { return glm::length(glm::cross(u, v)); }
  // Frame coordinates of a point on (or projected onto) the frame's plane.
  Vec2 local(const Vec3& x) const;
};

struct Polygon {
  uint32_t material = 0;
  uint32_t region = 0;         // index into Scene::regions: every triangle's
  Vec3 normal{0.0, 0.0, 1.0};  // front side
  double plane_d = 0.0;        // normal · x = plane_d
  Frame frame;
  double area = 0.0;           // area inside the polygon (sum of its triangles)
  std::vector<uint32_t> triangles;              // indices into Scene::triangles
  std::vector<std::array<Vec2, 3>> local_tris;  // the same triangles in frame coordinates
  std::vector<std::vector<Vec3>> loops;         // boundary: outer loops and holes, world space
  // Where smaller coplanar polygons facing the same way lie over parts of this one (a rug on a
  // floor, a box standing in a room's corner), the surface is what they leave: these convex
  // parts in frame coordinates, and `area` is theirs. Empty when nothing lies over it (the
  // surface is local_tris). `hidden_by` are the polygons over it.
  std::vector<std::vector<Vec2>> visible_parts;
  std::vector<uint32_t> hidden_by;
};

struct MergeOptions {
  double angle_tolerance = 1e-6;     // 1 − cos of the largest angle between merged normals
  double distance_tolerance = 1e-6;  // × scene diagonal: off-plane distance still coplanar
  // false: every triangle is a polygon of its own (the triangulated input the seed compares
  // complex polygons against).
  bool merge = true;
};

// What hideCoplanarOverlaps did.
struct OverlapStats {
  size_t trimmed = 0;  // polygons that lost a part to a smaller one over them
  size_t removed = 0;  // polygons wholly under others
};

// Merges adjacent coplanar triangles of one material, one region (and one facing) into polygons,
// then gives each point where coplanar polygons facing the same way overlap to the smallest of
// them (hideCoplanarOverlaps).
std::vector<Polygon> mergeCoplanarTriangles(const Scene& scene, const MergeOptions& options = {},
                                            OverlapStats* overlaps = nullptr);

// Where coplanar polygons facing the same way overlap, only one surface can be lit and seen
// there; each overlap goes to the smaller polygon (of two of one area, the earlier), and the
// larger keeps the rest (Polygon::visible_parts). A polygon left with no area is removed.
// Without this, a wall running under a box's zero-thickness face carries the room's light
// into the box, and a quad laid on a wall emits and reflects twice there. `distance` is the
// off-plane distance still coplanar, `angle_tolerance` 1 − cos of the largest angle.
OverlapStats hideCoplanarOverlaps(std::vector<Polygon>& polygons, double distance, double angle_tolerance);

}  // namespace rad
