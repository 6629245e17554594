#include "engine/solver/emitter_samples.h"

#include "engine/kernel/gauss_legendre.h"

#include <algorithm>
#include <cmath>

namespace rad {

std::vector<Vec3> emitterSamples(const Frame& f, const FrameRect& r, const Pieces& pieces,
                                 const Vec3& normal, double eps) {
  std::vector<Vec3> samples;
  // A sample outside the pieces would lie off the polygon, behind whatever meets its edge.
  const bool full = coversRect(pieces, r);
  const GaussRule g = gaussLegendre(2);
  for (double a : g.nodes)
    for (double b : g.nodes) {
      const Vec2 st(r.s0 + a * (r.s1 - r.s0), r.t0 + b * (r.t1 - r.t0));
      if (full || insidePieces(pieces, st)) samples.push_back(f.point(st.x, st.y) + eps * normal);
    }
  if (!samples.empty()) return samples;
  std::vector<std::pair<double, Vec2>> by_area;
  for (const auto& p : pieces) by_area.emplace_back(std::abs(signedArea(p)), centroid(p));
  std::stable_sort(by_area.begin(), by_area.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (size_t i = 0; i < std::min<size_t>(4, by_area.size()); ++i)
    samples.push_back(f.point(by_area[i].second.x, by_area[i].second.y) + eps * normal);
  return samples;
}

double visibleFraction(const Visibility& vis, const Vec3& from, const Vec3& n,
                       const std::vector<Vec3>& samples) {
  int counted = 0, visible = 0;
  for (const Vec3& y : samples) {
    if (glm::dot(n, y - from) <= 0.0) continue;
    ++counted;
    if (!vis.occluded(from, y)) ++visible;
  }
  return counted == 0 ? 1.0 : static_cast<double>(visible) / counted;
}

}  // namespace rad
