#pragma once
// The quadrature on a receiving element that the direct pass and the oracle share: its Gauss
// points over the frame rectangle (those outside the polygon marked), and the rectangle's sizes.
#include "engine/core/types.h"
#include "engine/mesh/basis.h"
#include "engine/mesh/hierarchy.h"
#include "engine/scene/polygon.h"

#include <algorithm>
#include <vector>

namespace rad {

constexpr int kMaxDepth = 24;
// Relative spread of a transfer over an element above which it is evaluated on the
// element's existing children rather than deposited as one average.
constexpr double kDepositSpread = 1e-3;

struct QuadPoint {
  Vec3 x;
  double w;
  bool inside = true;  // in the element's pieces: outside, the irradiance is not sampled
};

// The receiver's Gauss points over its frame rectangle. A point outside the polygon (a
// triangle's frame reaches behind the walls beside it) is marked and takes the mean of the
// points inside (fillOutside): the element's mean is then the polygon part's own, and a
// polynomial basis sees the function extended by a constant rather than by the dark outside.
std::vector<QuadPoint> receiverPoints(const Frame& f, const FrameRect& r, int n, const Pieces& pieces);

// Gives every point outside the pieces the weighted mean of the values inside.
template <class T>
void fillOutside(const std::vector<QuadPoint>& points, std::vector<T>& values) {
  if (values.empty()) return;
  T sum(0.0);
  double weight = 0.0;
  bool all_inside = true;
  for (size_t q = 0; q < points.size(); ++q) {
    all_inside = all_inside && points[q].inside;
    if (!points[q].inside) continue;
    sum += points[q].w * values[q];
    weight += points[q].w;
  }
  if (all_inside || !(weight > 0.0)) return;
  const T mean = sum / weight;
  for (size_t q = 0; q < points.size(); ++q)
    if (!points[q].inside) values[q] = mean;
}

inline double rectDiameter(const Frame& f, const FrameRect& r) {
  return glm::length((r.s1 - r.s0) * f.u + (r.t1 - r.t0) * f.v);
}
inline double rectArea(const Frame& f, const FrameRect& r) { return (r.s1 - r.s0) * (r.t1 - r.t0) * f.area(); }
inline double rectMaxEdge(const Frame& f, const FrameRect& r) {
  return std::max((r.s1 - r.s0) * glm::length(f.u), (r.t1 - r.t0) * glm::length(f.v));
}

// The unoccluded form factor from a point to an emitter given as world polygons (at most 1).
double formFactorToPieces(const Vec3& x, const Vec3& n, const std::vector<std::vector<Vec3>>& world,
                          const Vec3& emitter_normal);

}  // namespace rad
