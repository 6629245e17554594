#include "engine/kernel/clip.h"

#include <algorithm>
#include <cmath>

namespace rad {
namespace {

// One pass into a new polygon; fewer than three corners left is no polygon.
template <typename Point, typename Inside>
std::vector<Point> clipPass(const std::vector<Point>& poly, Inside inside) {
  std::vector<Point> out(2 * poly.size());
  out.resize(clipPassInto<Point>(poly, inside, out));
  return out.size() >= 3 ? out : std::vector<Point>{};
}

}  // namespace

Polygon2 clipToRect(const Polygon2& poly, double s0, double t0, double s1, double t1) {
  Polygon2 out = clipPass(poly, [&](const Vec2& p) { return p.x - s0; });
  out = clipPass(out, [&](const Vec2& p) { return s1 - p.x; });
  out = clipPass(out, [&](const Vec2& p) { return p.y - t0; });
  return clipPass(out, [&](const Vec2& p) { return t1 - p.y; });
}

double signedArea(const Polygon2& poly) {
  double a = 0.0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec2& p = poly[i];
    const Vec2& q = poly[(i + 1) % poly.size()];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * a;
}

Vec2 centroid(const Polygon2& poly) {
  const double a = signedArea(poly);
  if (std::abs(a) < 1e-300) {
    Vec2 mean(0.0);
    for (const auto& p : poly) mean += p;
    return poly.empty() ? mean : mean / static_cast<double>(poly.size());
  }
  Vec2 c(0.0);
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec2& p = poly[i];
    const Vec2& q = poly[(i + 1) % poly.size()];
    const double cross = p.x * q.y - q.x * p.y;
    c += (p + q) * cross;
  }
  return c / (6.0 * a);
}

namespace {

// The signed side of p against the directed edge (from, to): > 0 on its left.
double sideOf(const Vec2& from, const Vec2& to, const Vec2& p) {
  const Vec2 e = to - from, r = p - from;
  return e.x * r.y - e.y * r.x;
}

// b's corners counter-clockwise, so that its inside lies left of every edge.
Polygon2 counterClockwise(const Polygon2& b) {
  Polygon2 ccw = b;
  if (signedArea(ccw) < 0.0) std::reverse(ccw.begin(), ccw.end());
  return ccw;
}

}  // namespace

std::vector<Polygon2> subtractConvex(const Polygon2& a, const Polygon2& b, double min_area) {
  const Polygon2 ccw = counterClockwise(b);
  std::vector<Polygon2> pieces;
  // Peel a along b's edges: each edge's outside part of what is left is one piece; what is
  // left at the end lies inside b.
  Polygon2 rest = a;
  for (size_t i = 0; i < ccw.size() && !rest.empty(); ++i) {
    const Vec2 from = ccw[i], to = ccw[(i + 1) % ccw.size()];
    Polygon2 outside = clipPass(rest, [&](const Vec2& p) { return -sideOf(from, to, p); });
    if (std::abs(signedArea(outside)) > min_area) pieces.push_back(std::move(outside));
    rest = clipPass(rest, [&](const Vec2& p) { return sideOf(from, to, p); });
  }
  return pieces;
}

double overlapArea(const Polygon2& a, const Polygon2& b) {
  const Polygon2 ccw = counterClockwise(b);
  Polygon2 rest = a;
  for (size_t i = 0; i < ccw.size() && !rest.empty(); ++i) {
    const Vec2 from = ccw[i], to = ccw[(i + 1) % ccw.size()];
    rest = clipPass(rest, [&](const Vec2& p) { return sideOf(from, to, p); });
  }
  return std::abs(signedArea(rest));
}

}  // namespace rad
