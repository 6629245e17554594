#include "engine/kernel/emitter_samples.h"

#include "engine/kernel/gauss_legendre.h"

#include <algorithm>
#include <cmath>
#include <span>

namespace rad {

namespace {

// The points of the rectangle at the fractional positions `nodes` × `nodes` that lie in its
// pieces, else (a sliver between them) the centroids of its (up to four) largest pieces.
std::vector<Vec3> samplesAt(const Frame& f, const FrameRect& r, const Pieces& pieces, const Vec3& normal,
                            double eps, std::span<const double> nodes) {
  std::vector<Vec3> samples;
  // A sample outside the pieces would lie off the polygon, behind whatever meets its edge.
  const bool full = coversRect(pieces, r);
  for (double a : nodes)
    for (double b : nodes) {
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

}  // namespace

std::vector<Vec3> emitterSamples(const Frame& f, const FrameRect& r, const Pieces& pieces,
                                 const Vec3& normal, double eps) {
  return samplesAt(f, r, pieces, normal, eps, gaussLegendre(2).nodes);
}

std::vector<Vec3> penumbraSamples(const Frame& f, const FrameRect& r, const Pieces& pieces,
                                  const Vec3& normal, double eps, int n) {
  std::vector<double> nodes(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) nodes[static_cast<size_t>(i)] = (i + 0.5) / n;
  return samplesAt(f, r, pieces, normal, eps, nodes);
}

std::vector<Vec3> borderSamples(const Frame& f, const FrameRect& r, const Pieces& pieces, const Vec3& normal,
                                double eps) {
  static constexpr double kNodes[] = {kBorderInset, 0.5, 1.0 - kBorderInset};
  return samplesAt(f, r, pieces, normal, eps, kNodes);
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

namespace rad {

double kernelWeightedVisibleFraction(const Visibility& vis, const Vec3& from, const Vec3& n,
                                     const std::vector<Vec3>& samples, const Vec3& emitter_normal,
                                     std::span<const double> brightness) {
  double total = 0.0, visible = 0.0;
  for (size_t k = 0; k < samples.size(); ++k) {
    const Vec3& y = samples[k];
    const Vec3 d = y - from;
    const double r2 = glm::dot(d, d);
    const double w = r2 > 0.0 ? std::max(0.0, glm::dot(n, d)) * std::max(0.0, -glm::dot(emitter_normal, d)) / (r2 * r2)
                              : 0.0;
    if (!(w > 0.0)) continue;
    total += w;
    const double b = brightness.empty() ? 1.0 : brightness[k];
    if (b > 0.0 && !vis.occluded(from, y)) visible += w * b;
  }
  return total > 0.0 ? visible / total : 1.0;
}

}  // namespace rad
