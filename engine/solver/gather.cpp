// Irradiance at arbitrary points from the solved radiosity: the `illuminance` query and the
// residual estimate. Each surface's leaves are integrated in closed form (Lambert) with
// shadow rays; leaves close to the point are subdivided for visibility only.
#include "engine/kernel/form_factor.h"
#include "engine/kernel/gauss_legendre.h"
#include "engine/solver/emitter_samples.h"
#include "engine/solver/hierarchy.h"
#include "engine/solver/shooting_solver.h"
#include "engine/solver/sky_light.h"

#include <algorithm>
#include <cmath>

namespace rad {
namespace {

constexpr int kExtraVisibilityLevels = 3;
// A leaf wider than this fraction of its distance from the point is wide (see visibleFormFactor).
constexpr double kWideLeaf = 0.25;
constexpr int kWideLeafSamplesPerAxis = 16;
// The subdivision for visibility alone: any cut serves, the default decomposition is used.
const double kVisibilityStripAspect = BakeOptions{}.strip_aspect;

struct GatherContext {
  const Visibility& vis;
  const Frame& frame;
  const Vec3& emitter_normal;
  const Vec3& x;
  const Vec3& n;
  Vec3 ray_origin;
};

double piecesFormFactor(const GatherContext& c, const Pieces& pieces) {
  double f = 0.0;
  for (const auto& p : pieces) f += pointPolygonFormFactor(c.x, c.n, toWorld(c.frame, p), c.emitter_normal);
  return f;
}

// Visible form factor of one leaf's pieces: the closed form times the share of the leaf the
// point sees. Next to the point the leaf is cut and each part seen on its own (a near leaf's
// rays fan out). The share is four samples' where they agree; where they disagree (a shadow
// boundary crosses the leaf) it is taken from the kernel-weighted 5 × 5 grid the solver's
// penumbra deposits use (ShootingSolver, seePenumbraFinely), and a leaf spanning a wide angle,
// whose four samples can all agree while a blocker hides part of it, from a 16 × 16 grid.
double visibleFormFactor(const GatherContext& c, const FrameRect& r, const Pieces& pieces, int level) {
  const double f = piecesFormFactor(c, pieces);
  if (f <= 0.0) return 0.0;
  const Vec3 centre = c.frame.point(0.5 * (r.s0 + r.s1), 0.5 * (r.t0 + r.t1));
  const double diameter = glm::length((r.s1 - r.s0) * c.frame.u + (r.t1 - r.t0) * c.frame.v);
  const double distance = glm::length(centre - c.x);
  if (level < kExtraVisibilityLevels && distance < 2.0 * diameter) {
    double sum = 0.0;
    for (const FrameRect& child : childRects(r, c.frame, kVisibilityStripAspect)) {
      const Pieces p = clipPieces(pieces, child.s0, child.t0, child.s1, child.t1);
      if (!p.empty()) sum += visibleFormFactor(c, child, p, level + 1);
    }
    return sum;
  }
  const auto gridShare = [&](int n) {
    return kernelWeightedVisibleFraction(c.vis, c.ray_origin, c.n,
                                         penumbraSamples(c.frame, r, pieces, c.emitter_normal, c.vis.epsilon(), n),
                                         c.emitter_normal);
  };
  if (diameter > kWideLeaf * distance) return f * gridShare(kWideLeafSamplesPerAxis);
  const double v = visibleFraction(c.vis, c.ray_origin, c.n,
                                   emitterSamples(c.frame, r, pieces, c.emitter_normal, c.vis.epsilon()));
  if (v <= 0.0 || v >= 1.0) return f * v;
  return f * gridShare(kPenumbraSamplesPerAxis);
}

// A leaf whose radiosity is a polynomial: its Gauss sub-cells (widths the Gauss weights), each
// with the polynomial's value at its Gauss point, as the shooter integrates it.
Rgb polynomialGather(const GatherContext& c, const SurfaceHierarchy& h, int32_t index, const Pieces& pieces) {
  const FrameRect r = rectOf(h.elements[index]);
  const Coeffs b = h.coeffs(index, Field::radiosity);
  const int order = basisOrder(h.basis);
  const GaussRule g = gaussLegendre(order);
  double edge[kMaxBasisOrder + 1] = {0.0};
  for (int i = 0; i < order; ++i) edge[i + 1] = edge[i] + g.weights[i];
  edge[order] = 1.0;
  Rgb sum(0.0);
  for (int i = 0; i < order; ++i)
    for (int j = 0; j < order; ++j) {
      const Rgb value = glm::max(evaluate(h.basis, b, g.nodes[i], g.nodes[j]), Rgb(0.0));
      if (value == Rgb(0.0)) continue;
      const FrameRect cell{r.s0 + edge[i] * (r.s1 - r.s0), r.t0 + edge[j] * (r.t1 - r.t0),
                           r.s0 + edge[i + 1] * (r.s1 - r.s0), r.t0 + edge[j + 1] * (r.t1 - r.t0)};
      const Pieces p = clipPieces(pieces, cell.s0, cell.t0, cell.s1, cell.t1);
      if (!p.empty()) sum += value * visibleFormFactor(c, cell, p, 0);
    }
  return sum;
}

Rgb gatherFrom(const GatherContext& c, const SurfaceHierarchy& h, int32_t index, const Pieces& pieces) {
  const Element& e = h.elements[index];
  if (!e.isLeaf()) {
    Rgb sum(0.0);
    for (int32_t k = 0; k < e.child_count; ++k) {
      const Element& child = h.elements[e.first_child + k];
      if (child.radiosity == Rgb(0.0)) continue;
      const Pieces p = clipPieces(pieces, child.s0, child.t0, child.s1, child.t1);
      if (!p.empty()) sum += gatherFrom(c, h, e.first_child + k, p);
    }
    return sum;
  }
  if (e.radiosity == Rgb(0.0)) return Rgb(0.0);
  if (h.basis == BasisKind::haar) return e.radiosity * visibleFormFactor(c, rectOf(e), pieces, 0);
  return polynomialGather(c, h, index, pieces);
}

bool facesPoint(const Frame& f, const Vec3& emitter_normal, const Vec3& x, const Vec3& n, double eps) {
  if (glm::dot(emitter_normal, x - f.origin) <= eps) return false;
  const Vec3 corners[4] = {f.point(0, 0), f.point(1, 0), f.point(0, 1), f.point(1, 1)};
  return std::any_of(std::begin(corners), std::end(corners),
                     [&](const Vec3& p) { return glm::dot(n, p - x) > 0.0; });
}

}  // namespace

Rgb gatherIrradiance(const Scene& scene, const std::vector<Polygon>& polygons,
                     const Solution& solution, const Visibility& vis, const Vec3& x,
                     const Vec3& n, bool include_lights) {
  Rgb total(0.0);
  for (uint32_t si = 0; si < solution.surfaces.size(); ++si) {
    const Surface& s = solution.surfaces[si];
    const Polygon& p = polygons[s.polygon];
    const SurfaceHierarchy& h = solution.hierarchies[si];
    if (h.elements[0].radiosity == Rgb(0.0)) continue;
    if (!facesPoint(p.frame, s.normal, x, n, 0.1 * vis.epsilon())) continue;
    const GatherContext c{vis, p.frame, s.normal, x, n, x + vis.epsilon() * n};
    total += gatherFrom(c, h, 0, polygonPieces(p));
  }
  if (include_lights) {
    for (const auto& light : scene.lights) total += punctualIrradiance(light, vis, x, n);
    if (scene.sky) total += skyIrradiance(*scene.sky, vis, x, n).irradiance;
  }
  return total;
}

double estimateResidual(const Scene& scene, const std::vector<Polygon>& polygons,
                        const Solution& solution, const Visibility& vis, size_t samples) {
  struct Leaf {
    uint32_t surface;
    int32_t element;
  };
  std::vector<Leaf> leaves;
  for (uint32_t si = 0; si < solution.surfaces.size(); ++si) {
    const auto& elements = solution.hierarchies[si].elements;
    for (int32_t e = 0; e < static_cast<int32_t>(elements.size()); ++e)
      if (elements[e].isLeaf() && elements[e].coverage > 0.5) leaves.push_back({si, e});
  }
  if (leaves.empty()) return 0.0;
  const size_t stride = std::max<size_t>(1, leaves.size() / samples);
  double residual = 0.0, norm = 0.0;
  for (size_t i = stride / 2; i < leaves.size(); i += stride) {
    const Surface& s = solution.surfaces[leaves[i].surface];
    const Frame& f = polygons[s.polygon].frame;
    const Element& e = solution.hierarchies[leaves[i].surface].elements[leaves[i].element];
    const double sc = 0.5 * (e.s0 + e.s1), tc = 0.5 * (e.t0 + e.t1);
    const Vec3 centre = f.point(sc, tc);
    const Rgb gathered = gatherIrradiance(scene, polygons, solution, vis, centre, s.normal);
    const double area = elementArea(f, e);
    const Rgb held = solution.irradianceAt(leaves[i].surface, sc, tc);
    residual += area * std::abs(luminance(s.reflectance * (gathered - held)));
    norm += area * luminance(e.radiosity);
  }
  return norm > 0.0 ? residual / norm : 0.0;
}

}  // namespace rad
