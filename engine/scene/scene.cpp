#include "engine/scene/scene.h"

#include <limits>

namespace rad {

double Scene::diagonal() const {
  Vec3 lo(std::numeric_limits<double>::infinity());
  Vec3 hi(-std::numeric_limits<double>::infinity());
  for (const auto& t : triangles)
    for (const auto& p : t.p) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  return triangles.empty() ? 0.0 : glm::length(hi - lo);
}

}  // namespace rad
