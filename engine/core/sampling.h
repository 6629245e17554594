#pragma once
// Deterministic sampling helpers shared by link discovery and the point query.
#include "engine/core/types.h"

#include <cmath>
#include <cstdint>

namespace rad {

// The van der Corput radical inverse of k in the given base: a low-discrepancy sequence in [0, 1).
inline double radicalInverse(uint64_t k, uint64_t base) {
  const double inv = 1.0 / static_cast<double>(base);
  double f = inv, r = 0.0;
  while (k > 0) {
    r += f * static_cast<double>(k % base);
    k /= base;
    f *= inv;
  }
  return r;
}

// Two unit vectors that make an orthonormal frame with the unit n.
inline void orthonormalBasis(const Vec3& n, Vec3& a, Vec3& b) {
  a = glm::normalize(std::abs(n.x) > 0.9 ? glm::cross(n, Vec3(0, 1, 0)) : glm::cross(n, Vec3(1, 0, 0)));
  b = glm::cross(n, a);
}

// The direction above the frame (a, b, n) at sin²θ = u and azimuth phi: u uniform in [0, 1)
// gives the cosine-weighted hemisphere, each direction standing for the same projected solid angle.
inline Vec3 cosineDirection(const Vec3& a, const Vec3& b, const Vec3& n, double u, double phi) {
  const double sin_t = std::sqrt(u), cos_t = std::sqrt(1.0 - u);
  return glm::normalize(sin_t * std::cos(phi) * a + sin_t * std::sin(phi) * b + cos_t * n);
}

}  // namespace rad
