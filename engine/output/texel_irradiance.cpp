#include "engine/output/texel_irradiance.h"

#include "engine/core/sampling.h"
#include "engine/kernel/emitter_samples.h"
#include "engine/kernel/form_factor.h"
#include "engine/kernel/light_irradiance.h"
#include "engine/mesh/hierarchy.h"
#include "engine/solver/sky_light.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace rad {
namespace {

// An emitter part nearer than this many diameters is cut: its rays fan out.
constexpr double kNearDiameters = 2.0;
constexpr int kMaxEmitterLevels = 4;
// A leaf whose four direct samples differ by more than this share of their largest is
// averaged over a 4 × 4 grid: a shadow edge crosses it.
constexpr double kLeafDirectSpread = 0.05;
constexpr int kLeafPenumbraSamples = 4;
// The reflected light's plane is fitted to the leaves a 5 × 5 grid two leaves wide meets, within
// kFitRadius leaves; a leaf whose light differs from the point's own leaf's by more than
// kLeafDifference (a share of the larger) counts only when the point sees its centroid.
constexpr int kFitTaps = 5;
constexpr double kFitRadius = 1.25;
constexpr double kLeafDifference = 0.1;
constexpr double kFitConditioning = 1e-3;
// The cosine rays per axis of the closure test.
constexpr int kClosureRaysPerAxis = 4;
// The cosine rays per axis from each leaf that find where its reflected light comes from.
constexpr int kIndirectRaysPerAxis = 8;

double formFactorOf(const Frame& frame, const Vec3& emitter_normal, const Pieces& pieces, const Vec3& x,
                    const Vec3& n) {
  double f = 0.0;
  for (const auto& piece : pieces) f += pointPolygonFormFactor(x, n, toWorld(frame, piece), emitter_normal);
  return std::max(f, 0.0);
}

Vec3 surfacePoint(const Frame& frame, const Vec2& st) { return frame.point(st.x, st.y); }

// `visit(d)` for each direction of a stratified cosine-weighted grid of per_axis² about n.
template <class Visit>
void forCosineGrid(const Vec3& n, int per_axis, Visit visit) {
  Vec3 a, b;
  orthonormalBasis(n, a, b);
  for (int j = 0; j < per_axis; ++j)
    for (int i = 0; i < per_axis; ++i)
      visit(cosineDirection(a, b, n, (i + 0.5) / per_axis, 2.0 * std::numbers::pi * (j + 0.5) / per_axis));
}

}  // namespace

std::vector<Rgb> ElementTexels::evaluate(uint32_t surface, std::span<const TexelSite> sites) const {
  const auto h = solution_.hierarchy(surface);
  std::vector<Rgb> out;
  out.reserve(sites.size());
  for (const TexelSite& site : sites) {
    if (site.sub_count == 0) {
      out.push_back(h->valueAt(Field::irradiance, site.st.x, site.st.y));
      continue;
    }
    Rgb sum(0.0);
    for (int k = 0; k < site.sub_count; ++k) sum += h->valueAt(Field::irradiance, site.sub[k].x, site.sub[k].y);
    out.push_back(sum / double(site.sub_count));
  }
  return out;
}

DirectLight::DirectLight(const Scene& scene, const std::vector<Polygon>& polygons, const Solution& solution,
                         const Visibility& vis)
    : scene_(scene), vis_(vis), culling_(scene, polygons, solution, vis) {
  for (const Surface& s : solution.surfaces)
    if (s.exitance != Rgb(0.0)) {
      const Polygon& p = polygons.at(s.polygon);
      emitters_.push_back({p.frame, s.normal, s.exitance, polygonPieces(p)});
    }
}

// The closed-form factor of the part times the share of it the point sees: four samples where
// they agree and the part is not near, else the part's quarters, down to a kernel-weighted
// 5 × 5 grid.
double DirectLight::emitterVisibleFormFactor(const Emitter& e, const Vec3& x, const Vec3& n, const FrameRect& r,
                                             const Pieces& pieces, int level, Vec3* moment) const {
  const double f = formFactorOf(e.frame, e.normal, pieces, x, n);
  if (f <= 0.0) return 0.0;
  const Vec3 origin = x + vis_.epsilon() * n;
  const Vec3 centre = e.frame.point(0.5 * (r.s0 + r.s1), 0.5 * (r.t0 + r.t1));
  const double diameter = glm::length((r.s1 - r.s0) * e.frame.u + (r.t1 - r.t0) * e.frame.v);
  const bool near = glm::length(centre - x) < kNearDiameters * diameter;
  const auto seen = [&](double visible) {
    if (moment && visible > 0.0 && glm::length(centre - x) > 0.0) *moment += visible * glm::normalize(centre - x);
    return visible;
  };
  if (!near) {
    const double v = visibleFraction(vis_, origin, n, emitterSamples(e.frame, r, pieces, e.normal, vis_.epsilon()));
    if (v <= 0.0 || v >= 1.0) return seen(f * v);
  }
  if (level + 1 < kMaxEmitterLevels) {
    double sum = 0.0;
    for (const FrameRect& q : childRects(r, e.frame, 0.0)) {  // quarters
      const Pieces p = clipPieces(pieces, q.s0, q.t0, q.s1, q.t1);
      if (!p.empty()) sum += emitterVisibleFormFactor(e, x, n, q, p, level + 1, moment);
    }
    return sum;
  }
  return seen(f * kernelWeightedVisibleFraction(
                      vis_, origin, n,
                      penumbraSamples(e.frame, r, pieces, e.normal, vis_.epsilon(), kPenumbraSamplesPerAxis),
                      e.normal));
}

Rgb DirectLight::at(const Vec3& x, const Vec3& n, std::span<const ReachingLight> lights, Vec3* moment) const {
  Rgb e(0.0);
  for (const ReachingLight& reach : lights) {
    const PunctualLight& light = scene_.lights[reach.light];
    const Rgb part = punctualIrradiance(light, vis_, x, n);
    e += part;
    if (moment && part != Rgb(0.0))
      *moment += luminance(part) * (light.type == LightType::directional ? -light.direction
                                                                         : glm::normalize(light.position - x));
  }
  if (scene_.sky) {
    const SkySample sky = skyIrradiance(*scene_.sky, vis_, x, n);
    e += sky.irradiance;
    if (moment) *moment += sky.moment;
  }
  for (const Emitter& emitter : emitters_) {
    Vec3 part_moment(0.0);
    e += emitter.exitance * emitterVisibleFormFactor(emitter, x, n, FrameRect{0.0, 0.0, 1.0, 1.0}, emitter.pieces, 0,
                                                     moment ? &part_moment : nullptr);
    if (moment) *moment += luminance(emitter.exitance) * part_moment;
  }
  return e;
}

GatheredTexels::GatheredTexels(const Scene& scene, const std::vector<Polygon>& polygons, const Solution& solution,
                               const Visibility& vis, bool directions)
    : polygons_(polygons), solution_(solution), vis_(vis), direct_(scene, polygons, solution, vis),
      with_directions_(directions), leaves_(solution.surfaces.size()) {
  tbb::parallel_for(size_t(0), solution.surfaces.size(), [&](size_t s) { leaves_[s] = leafIndirect(uint32_t(s)); });
}

bool GatheredTexels::closedAt(const Vec3& x, const Vec3& n) const {
  const Vec3 origin = x + vis_.epsilon() * n;
  const auto first = vis_.intersect(origin, n, 0.0, vis_.farDistance());
  if (!first || !first->back) return false;
  int back = 0;
  forCosineGrid(n, kClosureRaysPerAxis, [&](const Vec3& d) {
    const auto hit = vis_.intersect(origin, d, 0.0, vis_.farDistance());
    back += hit && hit->back;
  });
  return 2 * back >= kClosureRaysPerAxis * kClosureRaysPerAxis;
}

// Each leaf's mean irradiance less its mean direct light, over its open part: the light the leaf
// got from other surfaces' reflection, which varies slowly and so survives a filter one leaf wide.
GatheredTexels::LeafLight GatheredTexels::leafIndirect(uint32_t surface) const {
  const Surface& s = solution_.surfaces[surface];
  const Polygon& polygon = polygons_.at(s.polygon);
  const Pieces all = polygonPieces(polygon);
  const auto h = solution_.hierarchy(surface);
  LeafLight out{std::vector<glm::vec3>(h->elements.size(), glm::vec3(0.0f)),
                std::vector<float>(h->elements.size(), 0.0f), std::vector<Vec2>(h->elements.size(), Vec2(0.0)),
                std::vector<glm::vec3>(with_directions_ ? h->elements.size() : 0, glm::vec3(0.0f))};
  const double eps = vis_.epsilon();
  const std::vector<ReachingLight> lights = direct_.lightsReaching(surface);
  // The mean direct light over the open points, the open share, and the spread of the direct
  // light's luminance over them (a share of the largest).
  struct Means {
    Rgb direct{0.0};
    double open = 0.0, spread = 0.0;
    Vec2 centre{0.0};
  };
  const auto meansOver = [&](const std::vector<Vec3>& points) {
    Means m;
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    int open = 0;
    for (const Vec3& x : points) {
      if (closedAt(x, s.normal)) continue;
      const Rgb d = direct_.at(x, s.normal, lights);
      m.direct += d;
      m.centre += polygon.frame.local(x);
      ++open;
      lo = std::min(lo, luminance(d));
      hi = std::max(hi, luminance(d));
    }
    if (open == 0) return m;
    m.direct /= double(open);
    m.centre /= double(open);
    m.open = double(open) / double(points.size());
    m.spread = hi > 0.0 ? (hi - lo) / hi : 0.0;
    return m;
  };
  for (size_t k = 0; k < h->elements.size(); ++k) {
    const Element& leaf = h->elements[k];
    if (!leaf.isLeaf() || leaf.coverage <= 0.0) continue;
    const FrameRect r = rectOf(leaf);
    const Pieces pieces = clipPieces(all, r.s0, r.t0, r.s1, r.t1);
    if (pieces.empty()) continue;
    const std::vector<Vec3> points = emitterSamples(polygon.frame, r, pieces, s.normal, eps);
    if (points.empty()) continue;
    Means m = meansOver(points);
    if (m.spread > kLeafDirectSpread || (m.open > 0.0 && m.open < 1.0)) {
      const auto grid = penumbraSamples(polygon.frame, r, pieces, s.normal, eps, kLeafPenumbraSamples);
      if (!grid.empty()) m = meansOver(grid);
    }
    if (m.open <= 0.0) continue;
    // E = open · (D + I) over the leaf: the open part's reflected light is E / open − D.
    out.indirect[k] = glm::vec3(leaf.irradiance / m.open - m.direct);
    out.open[k] = float(m.open);
    out.centre[k] = m.centre;
    if (with_directions_) out.direction[k] = leafIndirectDirection(surfacePoint(polygon.frame, m.centre), s.normal);
  }
  return out;
}

// Σ b ω / Σ b over cosine rays from x: b the reflected radiosity ρE where each ray lands (a
// cosine-weighted ray's share of the irradiance is its b / N). Nothing reflected seen: the
// uniform hemisphere's 2/3 n.
glm::vec3 GatheredTexels::leafIndirectDirection(const Vec3& x, const Vec3& n) const {
  const Vec3 origin = x + vis_.epsilon() * n;
  Vec3 moment(0.0);
  double total = 0.0;
  forCosineGrid(n, kIndirectRaysPerAxis, [&](const Vec3& d) {
    const auto hit = vis_.intersect(origin, d, 0.0, vis_.farDistance());
    if (!hit || hit->polygon >= solution_.surface_of.size()) return;
    const int32_t seen = solution_.surface_of[hit->polygon][hit->back ? 1 : 0];
    if (seen < 0) return;
    const Vec2 st = glm::clamp(polygons_.at(hit->polygon).frame.local(hit->point), Vec2(0.0), Vec2(1.0));
    const double reflected =
        luminance(solution_.surfaces[seen].reflectance * solution_.irradianceAt(uint32_t(seen), st.x, st.y));
    if (!(reflected > 0.0)) return;
    moment += reflected * d;
    total += reflected;
  });
  return glm::vec3(total > 0.0 ? moment / total : (2.0 / 3.0) * n);
}

Vec3 GatheredTexels::indirectDirectionAt(const SurfaceHierarchy& h, const LeafLight& leaves, const Frame& frame,
                                         const Vec2& st) const {
  const FitTaps taps = fitTaps(h, leaves, frame, st);
  Vec3 sum(0.0);
  double w_sum = 0.0;
  for (int i = 0; i < taps.count; ++i) {
    sum += taps.taps[i].w * Vec3(leaves.direction[taps.taps[i].leaf]);
    w_sum += taps.taps[i].w;
  }
  return w_sum > 0.0 ? sum / w_sum : Vec3(0.0);
}

GatheredTexels::FitTaps GatheredTexels::fitTaps(const SurfaceHierarchy& h, const LeafLight& leaves, const Frame& frame,
                                                const Vec2& st) const {
  FitTaps taps;
  static_assert(kFitTaps * kFitTaps <= std::tuple_size_v<decltype(taps.taps)>);
  taps.own = h.leafIndexAt(st.x, st.y);
  const Element& at = h.elements[taps.own];
  const Vec2 size(at.s1 - at.s0, at.t1 - at.t0);
  const Vec2 metres(glm::length(frame.u), glm::length(frame.v));
  const double radius = kFitRadius * std::max(size.x * metres.x, size.y * metres.y);
  int32_t found[kFitTaps * kFitTaps];
  int count = 0;
  for (int b = 0; b < kFitTaps; ++b)
    for (int a = 0; a < kFitTaps; ++a) {
      const Vec2 offset(double(a) / (kFitTaps - 1) - 0.5, double(b) / (kFitTaps - 1) - 0.5);
      const Vec2 q = glm::clamp(st + 2.0 * offset * size, Vec2(0.0), Vec2(1.0));
      const int32_t k = h.leafIndexAt(q.x, q.y);
      if (leaves.open[k] <= 0.0f || std::find(found, found + count, k) != found + count) continue;
      found[count++] = k;
      const Vec2 d = (leaves.centre[k] - st) * metres;
      const double dist = glm::length(d);
      if (dist >= radius && k != taps.own) continue;
      const double w = k == taps.own && dist >= radius ? 1e-3 : std::pow(1.0 - dist / radius, 2) + 1e-6;
      taps.taps[taps.count++] = {k, d, w};
    }
  return taps;
}

// The reflected light at st: the plane fitted to the leaves met by a 5 × 5 grid two leaves wide
// around st, each at its centroid, weighted (1 − d/R)² with R 1.25 leaves.
Rgb GatheredTexels::reflectedAt(const SurfaceHierarchy& h, const LeafLight& leaves, const Frame& frame,
                                const Vec3& lift, const Vec2& st) const {
  const FitTaps taps = fitTaps(h, leaves, frame, st);
  const int32_t own = taps.own;
  const Vec3 x = frame.point(st.x, st.y) + lift;
  const double own_luminance = luminance(Rgb(leaves.indirect[own]));
  // Normal equations of the weighted plane fit, in metres about st.
  double m[3][3] = {}, w_sum = 0.0;
  Rgb rhs[3] = {Rgb(0.0), Rgb(0.0), Rgb(0.0)}, mean(0.0);
  Rgb lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (int i = 0; i < taps.count; ++i) {
    const auto [k, d, w] = taps.taps[i];
    const Rgb v(leaves.indirect[k]);
    const double other = luminance(v);
    const bool differs = std::abs(other - own_luminance) > kLeafDifference * std::max(other, own_luminance);
    if (k != own && differs && vis_.occluded(x, frame.point(leaves.centre[k].x, leaves.centre[k].y) + lift)) continue;
    const double basis[3] = {1.0, d.x, d.y};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) m[r][c] += w * basis[r] * basis[c];
      rhs[r] += w * basis[r] * v;
    }
    mean += w * v;
    w_sum += w;
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
  }
  if (w_sum <= 0.0) return glm::max(Rgb(leaves.indirect[own]), Rgb(0.0));
  mean /= w_sum;
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  // Fewer than three leaves off one line: the weighted mean.
  const double scale = m[0][0] * m[1][1] * m[2][2];
  if (!(scale > 0.0) || std::abs(det) < kFitConditioning * scale) return glm::max(mean, Rgb(0.0));
  // The plane's value at st: Cramer's rule for the constant term.
  const Rgb value = (rhs[0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (rhs[1] * m[2][2] - m[1][2] * rhs[2]) +
                     m[0][2] * (rhs[1] * m[2][1] - m[1][1] * rhs[2])) /
                    det;
  // An extrapolation stays within half the neighbours' spread of their range.
  const Rgb spread = 0.5 * (hi - lo);
  return glm::max(glm::clamp(value, lo - spread, hi + spread), Rgb(0.0));
}

template <class T, class Shade>
std::vector<T> GatheredTexels::perOpenSite(uint32_t surface, std::span<const TexelSite> sites, Shade shade) const {
  const Surface& s = solution_.surfaces[surface];
  const auto h = solution_.hierarchy(surface);
  const SiteContext c{s, polygons_.at(s.polygon).frame, *h, leaves_[surface], vis_.epsilon() * s.normal,
                      direct_.lightsReaching(surface)};
  std::vector<T> out;
  out.reserve(sites.size());
  for (const TexelSite& site : sites) {
    const Vec3 x = surfacePoint(c.frame, site.st);
    const int32_t own = h->leafIndexAt(site.st.x, site.st.y);
    const bool closed = c.leaves.open[own] < 1.0f && closedAt(x, s.normal);
    out.push_back(closed ? T(0.0) : shade(c, x, site.st));
  }
  return out;
}

std::vector<Rgb> GatheredTexels::evaluate(uint32_t surface, std::span<const TexelSite> sites) const {
  return perOpenSite<Rgb>(surface, sites, [&](const SiteContext& c, const Vec3& x, const Vec2& st) {
    return direct_.at(x, c.surface.normal, c.lights) + reflectedAt(c.h, c.leaves, c.frame, c.lift, st);
  });
}

std::vector<Vec3> GatheredTexels::directions(uint32_t surface, std::span<const TexelSite> sites) const {
  if (!with_directions_) throw std::logic_error("GatheredTexels::directions needs the directions constructor");
  return perOpenSite<Vec3>(surface, sites, [&](const SiteContext& c, const Vec3& x, const Vec2& st) {
    Vec3 moment(0.0);
    const double direct = luminance(direct_.at(x, c.surface.normal, c.lights, &moment));
    const double reflected = luminance(reflectedAt(c.h, c.leaves, c.frame, c.lift, st));
    moment += reflected * indirectDirectionAt(c.h, c.leaves, c.frame, st);
    const double total = direct + reflected;
    Vec3 d = total > 0.0 ? moment / total : Vec3(0.0);
    const double length = glm::length(d);
    if (!std::isfinite(length)) d = Vec3(0.0);
    else if (length > 1.0) d /= length;  // a sum of unit vectors weighted by their shares: only rounding
    return d;
  });
}

std::vector<Rgb> DirectionTexels::evaluate(uint32_t surface, std::span<const TexelSite> sites) const {
  std::vector<Rgb> out;
  out.reserve(sites.size());
  for (const Vec3& d : texels_.directions(surface, sites)) out.push_back(Rgb(0.5) + 0.5 * d);
  return out;
}

std::unique_ptr<TexelIrradiance> makeTexelIrradiance(TexelMethod method, const Scene& scene,
                                                     const std::vector<Polygon>& polygons,
                                                     const Solution& solution, const Visibility& vis,
                                                     bool directions) {
  if (method == TexelMethod::element) return std::make_unique<ElementTexels>(solution);
  return std::make_unique<GatheredTexels>(scene, polygons, solution, vis, directions);
}

}  // namespace rad
