#pragma once
// Visibility by Embree 3 rays over the merged polygons' triangles: the exact component, and the
// first-hit and uncertain-case rays of the others.
#include "engine/core/types.h"
#include "engine/scene/polygon.h"
#include "engine/visibility/visibility.h"

#include <memory>
#include <optional>
#include <vector>

namespace rad {

class EmbreeScene final : public Visibility {
 public:
  EmbreeScene(const Scene& scene, const std::vector<Polygon>& polygons);
  ~EmbreeScene() override;
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // True when the open segment between a and b is blocked. Thread-safe.
  bool occluded(const Vec3& a, const Vec3& b) const override;
  // Nearest hit along origin + t·direction (direction unit) for t in (tnear, tfar).
  std::optional<RayHit> intersect(const Vec3& origin, const Vec3& direction, double tnear,
                                  double tfar) const override;
  // Distance used to keep shadow-ray ends off their own surfaces.
  double epsilon() const override { return epsilon_; }
  // Far enough to leave the scene: the end of a ray towards a directional light.
  double farDistance() const override { return far_; }
  uint64_t raysCast() const override;
  VisibilityReport report() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double epsilon_ = 1e-6;
  double far_ = 1.0;
};

}  // namespace rad
