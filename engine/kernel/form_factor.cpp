#include "engine/kernel/form_factor.h"

#include "engine/kernel/clip.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <span>

namespace rad {
namespace {

// Cephes' arctangent (Moshier): t + t³ P(t²)/Q(t²) on [0, 0.66], relative error 2.6e-18; from
// 0.66 to 1 through atan t = π/4 + atan((t − 1)/(t + 1)).
double atanUnit(double t) {
  constexpr double kPio4 = 0.785398163397448309616, kMoreBits = 6.123233995736765886130e-17;
  const bool upper = t > 0.66;
  const double u = upper ? (t - 1.0) / (t + 1.0) : t;
  const double z = u * u;
  const double p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z - 7.500855792314704667340e1) * z -
                    1.228866684490136173410e2) * z - 6.485021904942025371773e1;
  const double q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z + 4.328810604912902668951e2) * z +
                    4.853903996359136964868e2) * z + 1.945506571482613964425e2;
  const double r = u + u * z * (p / q);
  return upper ? kPio4 + (r + 0.5 * kMoreBits) : r;
}

// Lambert: F = 1/(2π) Σ_k γ_k n · (R_k × R_k+1)/|R_k × R_k+1|, γ_k the angle between R_k, R_k+1.
// `r` holds the corners relative to x, and `r2` their squared lengths.
double lambertContour(const Vec3& n, std::span<const Vec3> r, std::span<const double> r2) {
  double sum = 0.0;
  for (size_t k = 0; k < r.size(); ++k) {
    const size_t next = k + 1 == r.size() ? 0 : k + 1;
    const Vec3& a = r[k];
    const Vec3& b = r[next];
    const Vec3 c = glm::cross(a, b);
    const double c2 = glm::dot(c, c);
    // x on the edge's line (|a × b| <= 1e-15 |a| |b|): that edge subtends no projected area.
    if (c2 <= 1e-30 * r2[k] * r2[next]) continue;
    const double c_len = std::sqrt(c2);
    const double gamma = angleFromSinCos(c_len, glm::dot(a, b));
    sum += gamma * glm::dot(n, c) / c_len;
  }
  return std::abs(sum) / (2.0 * std::numbers::pi);
}

// Room for the clipped contour on the stack: the kernel runs at every quadrature point of every
// interaction, and a heap allocation per call cost as much as the clipping itself. Convex pieces
// of the hierarchy have few corners; a larger polygon takes the heap.
constexpr size_t kStackCorners = 16;

double contourAboveTangentPlane(const Vec3& n, std::span<Vec3> r, std::span<Vec3> clipped,
                                std::span<double> squared_lengths) {
  bool all_above = true;
  for (const Vec3& v : r) all_above = all_above && glm::dot(n, v) >= 0.0;
  std::span<const Vec3> contour = r;
  if (!all_above) {
    // The part above x's tangent plane.
    const size_t count = clipPassInto<Vec3>(r, [&](const Vec3& a) { return glm::dot(n, a); }, clipped);
    if (count < 3) return 0.0;
    contour = clipped.first(count);
  }
  for (size_t k = 0; k < contour.size(); ++k) squared_lengths[k] = glm::dot(contour[k], contour[k]);
  return lambertContour(n, contour, squared_lengths.first(contour.size()));
}

}  // namespace

double angleFromSinCos(double y, double x) {
  constexpr double kPio2 = 1.57079632679489661923, kPi = 3.14159265358979323846;
  constexpr double kMoreBits = 6.123233995736765886130e-17, kPiLow = 1.2246467991473531772e-16;
  const double ax = std::abs(x);
  if (y == 0.0 && ax == 0.0) return 0.0;  // as atan2(0, ±0) for +0; a NaN goes on as NaN
  // atan(y / |x|) from the smaller over the larger, so that the ratio stays in [0, 1].
  const double first_octant = y <= ax ? atanUnit(y / ax) : (kPio2 - atanUnit(ax / y)) + kMoreBits;
  return x < 0.0 ? (kPi - first_octant) + kPiLow : first_octant;
}

double pointPolygonFormFactor(const Vec3& x, const Vec3& n, const std::vector<Vec3>& poly,
                              const Vec3& emitter_normal) {
  if (poly.size() < 3) return 0.0;
  if (glm::dot(emitter_normal, x - poly[0]) <= 0.0) return 0.0;
  // Relative to x: clipping against x's tangent plane and the contour integral both want them.
  // A clipped convex contour has at most one corner more; a concave one at most twice as many.
  const size_t room = 2 * poly.size();
  double f = 0.0;
  auto evaluate = [&](std::span<Vec3> r, std::span<Vec3> clipped, std::span<double> squared_lengths) {
    for (size_t k = 0; k < poly.size(); ++k) r[k] = poly[k] - x;
    f = contourAboveTangentPlane(n, r, clipped, squared_lengths);
  };
  if (room <= kStackCorners) {
    std::array<Vec3, kStackCorners> r, clipped;
    std::array<double, kStackCorners> squared_lengths;
    evaluate(std::span(r).first(poly.size()), clipped, squared_lengths);
  } else {
    std::vector<Vec3> r(poly.size()), clipped(room);
    std::vector<double> squared_lengths(room);
    evaluate(r, clipped, squared_lengths);
  }
  return std::isfinite(f) ? std::clamp(f, 0.0, 1.0) : 0.0;
}

}  // namespace rad
