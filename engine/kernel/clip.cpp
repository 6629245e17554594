#include "engine/kernel/clip.h"

#include <cmath>

namespace rad {
namespace {

// One Sutherland–Hodgman pass against the half-plane inside(p) >= 0, inside affine.
template <typename Point, typename Inside>
std::vector<Point> clipPass(const std::vector<Point>& poly, Inside inside) {
  std::vector<Point> out;
  if (poly.empty()) return out;
  out.reserve(poly.size() + 2);
  for (size_t i = 0; i < poly.size(); ++i) {
    const Point& a = poly[i];
    const Point& b = poly[(i + 1) % poly.size()];
    const double da = inside(a);
    const double db = inside(b);
    if (da >= 0.0) out.push_back(a);
    if ((da >= 0.0) != (db >= 0.0)) {
      const double t = da / (da - db);
      out.push_back(a + t * (b - a));
    }
  }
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

std::vector<Vec3> clipToHalfSpace(const std::vector<Vec3>& poly, const Vec3& x, const Vec3& n) {
  return clipPass(poly, [&](const Vec3& y) { return glm::dot(n, y - x); });
}

}  // namespace rad
