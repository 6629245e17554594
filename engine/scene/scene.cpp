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

namespace rad {

// ∫ L cos(zenith) dω over the upper hemisphere with L = L_z (1 + 2 sin θ)/3:
// 2π L_z/3 ∫ (1 + 2 s) s ds over s = sin θ ∈ [0, 1] = 2π L_z/3 · (1/2 + 2/3) = (7/9) π L_z.
double OvercastSky::horizontalIlluminance() const { return 7.0 / 9.0 * 3.14159265358979323846 * zenith_luminance; }

}  // namespace rad
