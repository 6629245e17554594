#include "engine/solver/element_quadrature.h"

#include "engine/kernel/form_factor.h"
#include "engine/kernel/gauss_legendre.h"

#include <cmath>

namespace rad {

// The receiver's Gauss points over its frame rectangle. A point outside the polygon (a
// triangle's frame reaches behind the walls beside it) is marked and takes the mean of the
// points inside (fillOutside): the element's mean is then the polygon part's own, and a
// polynomial basis sees the function extended by a constant rather than by the dark outside.
std::vector<QuadPoint> receiverPoints(const Frame& f, const FrameRect& r, int n, const Pieces& pieces) {
  const GaussRule g = gaussLegendre(n);
  const bool full = coversRect(pieces, r);
  std::vector<QuadPoint> points;
  points.reserve(static_cast<size_t>(n * n));
  bool any_inside = false;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double s = r.s0 + g.nodes[i] * (r.s1 - r.s0);
      const double t = r.t0 + g.nodes[j] * (r.t1 - r.t0);
      const bool inside = full || insidePieces(pieces, {s, t});
      any_inside = any_inside || inside;
      points.push_back({f.point(s, t), g.weights[i] * g.weights[j], inside});
    }
  if (!any_inside && !pieces.empty()) {
    // A sliver between the Gauss points: its largest piece's centroid stands for it.
    const auto largest = std::max_element(pieces.begin(), pieces.end(), [](const auto& a, const auto& b) {
      return std::abs(signedArea(a)) < std::abs(signedArea(b));
    });
    const Vec2 c = centroid(*largest);
    points.front().x = f.point(c.x, c.y);
    points.front().inside = true;
  }
  return points;
}

double formFactorToPieces(const Vec3& x, const Vec3& n, const std::vector<std::vector<Vec3>>& world,
                          const Vec3& emitter_normal) {
  double f = 0.0;
  for (const auto& piece : world) f += pointPolygonFormFactor(x, n, piece, emitter_normal);
  return std::min(f, 1.0);
}

}  // namespace rad
