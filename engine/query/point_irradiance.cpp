// Irradiance at arbitrary points from the solved radiosity: the `illuminance` query and the
// residual estimate. Each surface's leaves are integrated in closed form (Lambert) with
// shadow rays; leaves close to the point are subdivided for visibility only.
#include "engine/core/sampling.h"
#include "engine/kernel/form_factor.h"
#include "engine/kernel/gauss_legendre.h"
#include "engine/kernel/emitter_samples.h"
#include "engine/mesh/hierarchy.h"
#include "engine/query/point_irradiance.h"
#include "engine/mesh/surfaces_at.h"
#include "engine/solver/sky_light.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <utility>
#include <vector>

namespace rad {
namespace {

constexpr int kExtraVisibilityLevels = 3;
// A part wider than this fraction of its distance from the point is wide (see viewOf).
constexpr double kWideLeaf = 0.25;
constexpr int kMaxVisibilityLevels = 6;
// The share of a point's unoccluded irradiance above which a part is seen adaptively: seeing
// every part so costs an order of magnitude more time and moves the work plane's points by a
// tenth of a percent.
constexpr double kAdaptiveShare = 0.02;
constexpr int kWidePartSamplesPerAxis = 16;
// The subdivision for visibility alone: any cut serves, the default decomposition is used.
const double kVisibilityStripAspect = BakeOptions{}.strip_aspect;

struct GatherContext {
  const Visibility& vis;
  const Frame& frame;
  const Vec3& emitter_normal;
  const Vec3& x;
  const Vec3& n;
  Vec3 ray_origin;
  // A part carrying more than this irradiance unoccluded (a share of the point's estimate) is
  // seen adaptively; the others through fixed sample grids.
  double adaptive_above;
};

double piecesFormFactor(const GatherContext& c, const Pieces& pieces) {
  double f = 0.0;
  for (const auto& p : pieces) f += pointPolygonFormFactor(c.x, c.n, toWorld(c.frame, p), c.emitter_normal);
  return f;
}

// How the point sees one part of an emitter (a leaf, or a polynomial leaf's Gauss cell): its
// visible form factor, and whether that rests on four samples that all agreed (`coarse`, with
// the closed form `f` and the share `v` they saw) or on a finer look; `adaptive`: seen by
// viewOf's adaptive cut rather than the fixed grids.
struct PartView {
  double visible = 0.0;
  double f = 0.0;
  double v = 1.0;
  bool coarse = false;
  bool adaptive = false;
};

// An emitter's part: a rectangle of its frame and the polygon's pieces in it.
struct Part {
  FrameRect rect;
  Pieces pieces;
  double value = 0.0;  // its radiosity's luminance
};

std::vector<double> siblingVisibleFormFactors(const GatherContext& c, const std::vector<Part>& parts, int level,
                                              bool suspect, bool adaptive);

// The part's diameter, and the distance from the point to its centre.
std::pair<double, double> diameterAndDistance(const GatherContext& c, const FrameRect& r) {
  const Vec3 centre = c.frame.point(0.5 * (r.s0 + r.s1), 0.5 * (r.t0 + r.t1));
  return {glm::length((r.s1 - r.s0) * c.frame.u + (r.t1 - r.t0) * c.frame.v), glm::length(centre - c.x)};
}

double gridShare(const GatherContext& c, const FrameRect& r, const Pieces& pieces, int n) {
  return kernelWeightedVisibleFraction(c.vis, c.ray_origin, c.n,
                                       penumbraSamples(c.frame, r, pieces, c.emitter_normal, c.vis.epsilon(), n),
                                       c.emitter_normal);
}

// A part carrying a small share of the point's light, seen as before the adaptive view: cut
// next to the point, a 16 × 16 grid where it spans a wide angle, four samples where they agree,
// else the 5 × 5 grid.
PartView fixedGridView(const GatherContext& c, const FrameRect& r, const Pieces& pieces, double f, int level) {
  const auto [diameter, distance] = diameterAndDistance(c, r);
  if (level < kExtraVisibilityLevels && distance < 2.0 * diameter) {
    double sum = 0.0;
    for (const FrameRect& child : childRects(r, c.frame, kVisibilityStripAspect)) {
      const Pieces p = clipPieces(pieces, child.s0, child.t0, child.s1, child.t1);
      if (p.empty()) continue;
      const double fc = piecesFormFactor(c, p);
      if (fc > 0.0) sum += fixedGridView(c, child, p, fc, level + 1).visible;
    }
    return {sum, f, sum / f, false, false};
  }
  if (diameter > kWideLeaf * distance) {
    const double share = gridShare(c, r, pieces, kWidePartSamplesPerAxis);
    return {f * share, f, share, false, false};
  }
  const double v = visibleFraction(c.vis, c.ray_origin, c.n,
                                   emitterSamples(c.frame, r, pieces, c.emitter_normal, c.vis.epsilon()));
  if (v <= 0.0 || v >= 1.0) return {f * v, f, v, true, false};
  const double share = gridShare(c, r, pieces, kPenumbraSamplesPerAxis);
  return {f * share, f, share, false, false};
}

// Visible form factor of one part's pieces: the closed form times the share of the part the
// point sees, from four samples. The part is cut, and each child seen on its own with its own
// closed form, next to the point (a near part's rays fan out), where its samples disagree (a
// shadow boundary crosses it), where it spans a wide angle (its four samples can all agree
// while a blocker hides part of it), and where it is `suspect`: its siblings do not all see
// the same, so the boundary that crosses them likely crosses it too, between its samples (a
// suspect part whose corners and edge midpoints agree with its four samples is taken as they
// say). Down to 1/64 of the part, where the kernel-weighted 5 × 5 grid of the solver's penumbra
// deposits takes over: a straight shadow edge is resolved with rays along the edge only.
PartView viewOf(const GatherContext& c, const Part& part, int level, bool suspect, bool adaptive) {
  const FrameRect& r = part.rect;
  const Pieces& pieces = part.pieces;
  const double f = piecesFormFactor(c, pieces);
  if (f <= 0.0) return {};
  // At the top (level 0) a part is adaptive when it carries a large share; its parts inherit.
  adaptive = adaptive || (level == 0 && part.value * f > c.adaptive_above);
  if (!adaptive) return fixedGridView(c, r, pieces, f, level);
  const auto [diameter, distance] = diameterAndDistance(c, r);
  const bool near = level < kExtraVisibilityLevels && distance < 2.0 * diameter;
  if (!near) {
    const double v = visibleFraction(c.vis, c.ray_origin, c.n,
                                     emitterSamples(c.frame, r, pieces, c.emitter_normal, c.vis.epsilon()));
    const bool boundary = v > 0.0 && v < 1.0, wide = diameter > kWideLeaf * distance;
    if (!(boundary || wide || suspect)) return {f * v, f, v, true, true};
    if (suspect && !boundary && !wide) {
      const double b = visibleFraction(c.vis, c.ray_origin, c.n,
                                       borderSamples(c.frame, r, pieces, c.emitter_normal, c.vis.epsilon()));
      if (b == v) return {f * v, f, v, true, true};
    }
    if (level >= kMaxVisibilityLevels) {
      const double share = gridShare(c, r, pieces, kPenumbraSamplesPerAxis);
      return {f * share, f, share, false, true};
    }
  }
  std::vector<Part> children;
  for (const FrameRect& child : childRects(r, c.frame, kVisibilityStripAspect)) {
    Pieces p = clipPieces(pieces, child.s0, child.t0, child.s1, child.t1);
    if (!p.empty()) children.push_back({child, std::move(p), part.value});
  }
  double sum = 0.0;
  // A suspect part cut because its border saw the boundary: its children are suspect too, and
  // those whose own borders agree stop there.
  for (double v : siblingVisibleFormFactors(c, children, level + 1, suspect, true)) sum += v;
  return {sum, f, sum / f, false, true};
}

// Sibling parts (a cut part's children, a node's leaves, a polynomial leaf's Gauss cells) seen
// together: when they do not all see the same (one is partly hidden, or one is lit and another
// dark), those that rested on four agreeing samples are seen again as suspect (unless they
// were seen as suspect already).
std::vector<double> siblingVisibleFormFactors(const GatherContext& c, const std::vector<Part>& parts, int level,
                                              bool suspect, bool adaptive) {
  std::vector<PartView> views;
  views.reserve(parts.size());
  bool lit = false, dark = false, partial = false;
  for (const Part& p : parts) {
    views.push_back(viewOf(c, p, level, suspect, adaptive));
    const PartView& v = views.back();
    if (!(v.f > 0.0)) continue;
    // (1e-9: a part cut near the point sums its pieces' closed forms, which round off its own)
    if (!v.coarse) partial = partial || (v.v > 1e-9 && v.v < 1.0 - 1e-9);
    else (v.v > 0.0 ? lit : dark) = true;
  }
  const bool mixed = partial || (lit && dark);
  std::vector<double> visible(parts.size());
  for (size_t k = 0; k < parts.size(); ++k)
    visible[k] = mixed && views[k].coarse && views[k].adaptive && !suspect
                     ? viewOf(c, parts[k], level, true, true).visible
                     : views[k].visible;
  return visible;
}

// The parts a leaf is seen as, each with its radiosity: a Haar leaf whole; a leaf whose
// radiosity is a polynomial as its Gauss sub-cells (widths the Gauss weights), each with the
// polynomial's value at its Gauss point, as the shooter integrates it.
void addLeafParts(const SurfaceHierarchy& h, int32_t index, const Pieces& pieces, std::vector<Part>& parts,
                  std::vector<Rgb>& values) {
  const Element& e = h.elements[index];
  const FrameRect r = rectOf(e);
  if (h.basis == BasisKind::haar) {
    parts.push_back({r, pieces, luminance(e.radiosity)});
    values.push_back(e.radiosity);
    return;
  }
  const Coeffs b = h.coeffs(index, Field::radiosity);
  const int order = basisOrder(h.basis);
  const GaussRule g = gaussLegendre(order);
  double edge[kMaxBasisOrder + 1] = {0.0};
  for (int i = 0; i < order; ++i) edge[i + 1] = edge[i] + g.weights[i];
  edge[order] = 1.0;
  for (int i = 0; i < order; ++i)
    for (int j = 0; j < order; ++j) {
      const Rgb value = glm::max(evaluate(h.basis, b, g.nodes[i], g.nodes[j]), Rgb(0.0));
      if (value == Rgb(0.0)) continue;
      const FrameRect cell{r.s0 + edge[i] * (r.s1 - r.s0), r.t0 + edge[j] * (r.t1 - r.t0),
                           r.s0 + edge[i + 1] * (r.s1 - r.s0), r.t0 + edge[j + 1] * (r.t1 - r.t0)};
      Pieces p = clipPieces(pieces, cell.s0, cell.t0, cell.s1, cell.t1);
      if (p.empty()) continue;
      parts.push_back({cell, std::move(p), luminance(value)});
      values.push_back(value);
    }
}

Rgb gatherParts(const GatherContext& c, const std::vector<Part>& parts, const std::vector<Rgb>& values) {
  const std::vector<double> visible = siblingVisibleFormFactors(c, parts, 0, false, false);
  Rgb sum(0.0);
  for (size_t k = 0; k < parts.size(); ++k) sum += values[k] * visible[k];
  return sum;
}

// The leaves among a node's children are seen together, as siblings (their parts); the
// children that have children of their own, each on its own.
Rgb gatherFrom(const GatherContext& c, const SurfaceHierarchy& h, int32_t index, const Pieces& pieces) {
  const Element& e = h.elements[index];
  std::vector<Part> parts;
  std::vector<Rgb> values;
  if (e.isLeaf()) {
    if (e.radiosity == Rgb(0.0)) return Rgb(0.0);
    addLeafParts(h, index, pieces, parts, values);
    return gatherParts(c, parts, values);
  }
  Rgb sum(0.0);
  for (int32_t k = 0; k < e.child_count; ++k) {
    const Element& child = h.elements[e.first_child + k];
    if (child.radiosity == Rgb(0.0)) continue;
    const Pieces p = clipPieces(pieces, child.s0, child.t0, child.s1, child.t1);
    if (p.empty()) continue;
    if (child.isLeaf()) addLeafParts(h, e.first_child + k, p, parts, values);
    else sum += gatherFrom(c, h, e.first_child + k, p);
  }
  return sum + gatherParts(c, parts, values);
}

bool facesPoint(const Frame& f, const Vec3& emitter_normal, const Vec3& x, const Vec3& n, double eps) {
  if (glm::dot(emitter_normal, x - f.origin) <= eps) return false;
  const Vec3 corners[4] = {f.point(0, 0), f.point(1, 0), f.point(0, 1), f.point(1, 1)};
  return std::any_of(std::begin(corners), std::end(corners),
                     [&](const Vec3& p) { return glm::dot(n, p - x) > 0.0; });
}

}  // namespace

SeenFromPoint surfacesSeenFrom(const Solution& solution, const std::vector<Polygon>& polygons,
                               const Visibility& vis, const Vec3& x, const Vec3& n, int rays_per_axis) {
  Vec3 a, b;
  orthonormalBasis(n, a, b);
  const Vec3 origin = x + vis.epsilon() * n;
  SeenFromPoint seen;
  // One ray in each cell of a k × k grid over (sin²θ, φ): cosine-weighted, so every ray
  // stands for the same share of the projected hemisphere; jittered inside its cell.
  const int k = rays_per_axis;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      const auto index = static_cast<uint64_t>(i * k + j) + 1;
      const double u = (i + radicalInverse(index, 2)) / k;
      const double phi = 2.0 * std::numbers::pi * (j + radicalInverse(index, 3)) / k;
      const Vec3 dir = cosineDirection(a, b, n, u, phi);
      const auto hit = vis.intersect(origin, dir, vis.epsilon(), std::numeric_limits<double>::infinity());
      if (!hit) continue;
      appendSurfacesAt(solution, polygons, *hit, seen.surfaces);
      seen.box_min = glm::min(seen.box_min, hit->point);
      seen.box_max = glm::max(seen.box_max, hit->point);
    }
  std::sort(seen.surfaces.begin(), seen.surfaces.end());
  seen.surfaces.erase(std::unique(seen.surfaces.begin(), seen.surfaces.end()), seen.surfaces.end());
  return seen;
}

namespace {

// What lights a point: the surfaces that face it, in index order, and its unoccluded irradiance
// from their mean radiosity (the scale that says which parts carry enough of it to be seen
// adaptively). No hierarchy is read: a paged-out one costs a read.
struct FacingSurfaces {
  std::vector<uint32_t> surfaces;
  double unoccluded = 0.0;
};

FacingSurfaces facingSurfaces(const std::vector<Polygon>& polygons, const Solution& solution,
                              const Visibility& vis, const IrradianceQuery& q, QueryScope scope) {
  const Vec3& x = q.x;
  const Vec3& n = q.n;
  const SeenFromPoint seen =
      scope == QueryScope::seen ? surfacesSeenFrom(solution, polygons, vis, x, n) : SeenFromPoint{};
  // Small surfaces between the rays (chair legs, a desk's edge) lie among what the rays hit: a
  // surface whose frame reaches into the hit points' box is gathered too. Rooms beyond the
  // walls the rays stopped at lie outside it.
  const Vec3 grow(vis.epsilon());
  const auto inBox = [&](const Frame& f) {
    const Vec3 c[4] = {f.point(0, 0), f.point(1, 0), f.point(0, 1), f.point(1, 1)};
    const Vec3 lo = glm::min(glm::min(c[0], c[1]), glm::min(c[2], c[3]));
    const Vec3 hi = glm::max(glm::max(c[0], c[1]), glm::max(c[2], c[3]));
    return glm::all(glm::lessThanEqual(lo, seen.box_max + grow)) &&
           glm::all(glm::greaterThanEqual(hi, seen.box_min - grow));
  };
  const auto gathered = [&](uint32_t si) {
    return scope == QueryScope::facing || solution.surfaces[si].exitance != Rgb(0.0) ||
           std::binary_search(seen.surfaces.begin(), seen.surfaces.end(), si) ||
           inBox(polygons[solution.surfaces[si].polygon].frame);
  };
  FacingSurfaces facing;
  for (uint32_t si = 0; si < solution.surfaces.size(); ++si) {
    const Surface& s = solution.surfaces[si];
    const Polygon& p = polygons[s.polygon];
    const Rgb mean_radiosity = solution.meanRadiosity(si);
    if (mean_radiosity == Rgb(0.0) || !gathered(si)) continue;
    if (!facesPoint(p.frame, s.normal, x, n, 0.1 * vis.epsilon())) continue;
    facing.surfaces.push_back(si);
    for (const auto& piece : polygonPieces(p))
      facing.unoccluded += luminance(mean_radiosity) *
                           std::max(0.0, pointPolygonFormFactor(x, n, toWorld(p.frame, piece), s.normal));
  }
  return facing;
}

// The points gathered together: each surface's hierarchy is read once for all of them.
constexpr size_t kQueriesPerBatch = 256;

void gatherBatch(const Scene& scene, const std::vector<Polygon>& polygons, const Solution& solution,
                 const Visibility& vis, std::span<const IrradianceQuery> queries, bool include_lights,
                 QueryScope scope, std::span<Rgb> total) {
  std::vector<double> unoccluded(queries.size());
  std::vector<std::vector<uint32_t>> facing(queries.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, queries.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      FacingSurfaces f = facingSurfaces(polygons, solution, vis, queries[i], scope);
      facing[i] = std::move(f.surfaces);
      unoccluded[i] = f.unoccluded;
    }
  });
  // (surface, point) in surface order: every point adds its surfaces in index order, as one
  // point gathered alone does, and one hierarchy is held at a time (a paged floor is megabytes).
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  for (uint32_t i = 0; i < queries.size(); ++i)
    for (const uint32_t si : facing[i]) pairs.emplace_back(si, i);
  facing = {};
  std::sort(pairs.begin(), pairs.end());
  for (size_t begin = 0; begin < pairs.size();) {
    const uint32_t si = pairs[begin].first;
    size_t end = begin;
    while (end < pairs.size() && pairs[end].first == si) ++end;
    const Surface& s = solution.surfaces[si];
    const Polygon& p = polygons[s.polygon];
    const auto pieces = polygonPieces(p);
    const auto h = solution.hierarchy(si);
    tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 1), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t k = r.begin(); k != r.end(); ++k) {
        const uint32_t i = pairs[k].second;
        const Vec3& x = queries[i].x;
        const Vec3& n = queries[i].n;
        const GatherContext c{vis, p.frame, s.normal, x, n, x + vis.epsilon() * n, kAdaptiveShare * unoccluded[i]};
        total[i] += gatherFrom(c, *h, 0, pieces);
      }
    });
    begin = end;
  }
  if (!include_lights) return;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, queries.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      for (const auto& light : scene.lights) total[i] += punctualIrradiance(light, vis, queries[i].x, queries[i].n);
      if (scene.sky) total[i] += skyIrradiance(*scene.sky, vis, queries[i].x, queries[i].n).irradiance;
    }
  });
}

}  // namespace

std::vector<Rgb> irradianceAtPoints(const Scene& scene, const std::vector<Polygon>& polygons,
                                    const Solution& solution, const Visibility& vis,
                                    std::span<const IrradianceQuery> queries, bool include_lights,
                                    QueryScope scope) {
  std::vector<Rgb> total(queries.size(), Rgb(0.0));
  for (size_t b = 0; b < queries.size(); b += kQueriesPerBatch) {
    const size_t n = std::min(kQueriesPerBatch, queries.size() - b);
    gatherBatch(scene, polygons, solution, vis, queries.subspan(b, n), include_lights, scope,
                std::span<Rgb>(total).subspan(b, n));
  }
  return total;
}

Rgb irradianceAtPoint(const Scene& scene, const std::vector<Polygon>& polygons,
                     const Solution& solution, const Visibility& vis, const Vec3& x,
                     const Vec3& n, bool include_lights, QueryScope scope) {
  const IrradianceQuery q{x, n};
  return irradianceAtPoints(scene, polygons, solution, vis, std::span(&q, 1), include_lights, scope)[0];
}


}  // namespace rad
