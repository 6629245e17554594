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

}  // namespace rad
