#pragma once
// Polygon clipping used to restrict emitters to the part of an element inside its polygon.
#include "engine/core/types.h"

#include <cstddef>
#include <span>
#include <vector>

namespace rad {

using Polygon2 = std::vector<Vec2>;

// One Sutherland–Hodgman pass of `poly` against the half-plane inside(p) >= 0 (inside affine),
// into `out`, which has room for 2 × poly.size() corners; returns how many it wrote. The
// form-factor kernel clips into a buffer on its stack with it; clipToRect and the convex
// subtractions through a vector.
template <typename Point, typename Inside>
size_t clipPassInto(std::span<const Point> poly, Inside inside, std::span<Point> out) {
  size_t count = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Point& a = poly[i];
    const Point& b = poly[i + 1 == poly.size() ? 0 : i + 1];
    const double da = inside(a);
    const double db = inside(b);
    if (da >= 0.0) out[count++] = a;
    if ((da >= 0.0) != (db >= 0.0)) {
      const double t = da / (da - db);
      out[count++] = a + t * (b - a);
    }
  }
  return count;
}

// Clips a convex polygon to the rectangle [s0, s1] × [t0, t1] (Sutherland–Hodgman).
Polygon2 clipToRect(const Polygon2& poly, double s0, double t0, double s1, double t1);
double signedArea(const Polygon2& poly);
Vec2 centroid(const Polygon2& poly);

// A convex polygon less a convex polygon: disjoint convex pieces covering a \ b (a itself when
// they do not overlap, nothing when b covers a). Pieces of no more than `min_area` are dropped:
// where an edge of b runs along an edge of a, rounding would leave slivers of no area.
std::vector<Polygon2> subtractConvex(const Polygon2& a, const Polygon2& b, double min_area = 0.0);
// Area of the intersection of two convex polygons.
double overlapArea(const Polygon2& a, const Polygon2& b);

}  // namespace rad
