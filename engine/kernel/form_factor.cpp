#include "engine/kernel/form_factor.h"

#include "engine/kernel/clip.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rad {
namespace {

// Lambert: F = 1/(2π) Σ_k γ_k n · (R_k × R_k+1)/|R_k × R_k+1|, γ_k the angle between R_k, R_k+1.
double lambertContour(const Vec3& x, const Vec3& n, const std::vector<Vec3>& poly) {
  double sum = 0.0;
  for (size_t k = 0; k < poly.size(); ++k) {
    const Vec3 a = poly[k] - x;
    const Vec3 b = poly[(k + 1) % poly.size()] - x;
    const Vec3 c = glm::cross(a, b);
    const double c_len = glm::length(c);
    // x on the edge's line: that edge subtends no projected area.
    if (c_len <= 1e-15 * glm::length(a) * glm::length(b)) continue;
    const double gamma = std::atan2(c_len, glm::dot(a, b));
    sum += gamma * glm::dot(n, c) / c_len;
  }
  return std::abs(sum) / (2.0 * std::numbers::pi);
}

}  // namespace

double pointPolygonFormFactor(const Vec3& x, const Vec3& n, const std::vector<Vec3>& poly,
                              const Vec3& emitter_normal) {
  if (poly.size() < 3) return 0.0;
  if (glm::dot(emitter_normal, x - poly[0]) <= 0.0) return 0.0;
  const std::vector<Vec3> visible = clipToHalfSpace(poly, x, n);
  if (visible.size() < 3) return 0.0;
  const double f = lambertContour(x, n, visible);
  return std::isfinite(f) ? std::clamp(f, 0.0, 1.0) : 0.0;
}

}  // namespace rad
