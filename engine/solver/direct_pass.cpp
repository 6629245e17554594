#include "engine/solver/direct_pass.h"

#include "engine/kernel/light_irradiance.h"
#include "engine/solver/element_quadrature.h"
#include "engine/solver/light_culling.h"
#include "engine/solver/sky_light.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>

namespace rad {
namespace {

constexpr double kDirectTolerance = 0.1;
// Surfaces the direct pass lights between two looks at the memory budget.
constexpr size_t kDirectBlock = 256;
// ... when paged (DirectPass::run, SolverMesh::resetToEmission).
constexpr size_t kPagedDirectBlock = 16;
// How many times a direct pass over the memory budget starts again, each time coarser.
constexpr int kMaxDirectCoarsenings = 4;
// Shadow probes on an element whose quadrature points all agree on visibility: a blocker
// between the points (a box's shadow on a floor element metres wide) would go unseen. At
// least 8 per axis, spaced at most this many minimum element sizes apart, at most 64.
constexpr int kMinShadowProbes = 8;
constexpr int kMaxShadowProbes = 64;
constexpr double kShadowProbeSpacing = 6.0;

struct DirectSample {
  Rgb e{0.0};
  Rgb unshadowed{0.0};  // e without the shadow ray (punctual lights; the sky's own e)
  bool lit = false;       // the source reaches the point unblocked (all of the sky)
  bool shadowed = false;  // the source would reach it but is blocked (all of the sky)
};

DirectSample sampleDirect(const DirectSource& source, const Visibility& vis, const Vec3& x, const Vec3& n) {
  if (source.sky) {
    const SkySample s = skyIrradiance(*source.sky, vis, x, n);
    return {s.irradiance, s.irradiance, s.any_above_horizon && s.visible_fraction >= 1.0,
            s.any_above_horizon && s.visible_fraction <= 0.0};
  }
  const Rgb unshadowed = lightIrradianceUnshadowed(*source.light, x, n);
  if (unshadowed == Rgb(0.0)) return {};
  const Rgb e = punctualIrradiance(*source.light, vis, x, n);
  return {e, unshadowed, e != Rgb(0.0), e == Rgb(0.0)};
}

// True when a grid of shadow rays over the rectangle finds the punctual light blocked at some
// point it would reach and clear at another (partial visibility inside the element).
bool probesPartialShadow(const PunctualLight& light, const Visibility& vis, const Frame& f, const FrameRect& r,
                         const Vec3& n, double spacing) {
  auto count = [&](double edge) {
    return std::clamp(static_cast<int>(std::ceil(edge / spacing)), kMinShadowProbes, kMaxShadowProbes);
  };
  const int ns = count((r.s1 - r.s0) * glm::length(f.u)), nt = count((r.t1 - r.t0) * glm::length(f.v));
  bool lit = false, shadowed = false;
  for (int i = 0; i < ns; ++i)
    for (int j = 0; j < nt; ++j) {
      const Vec3 x = f.point(r.s0 + (i + 0.5) / ns * (r.s1 - r.s0), r.t0 + (j + 0.5) / nt * (r.t1 - r.t0));
      if (lightIrradianceUnshadowed(light, x, n) == Rgb(0.0)) continue;
      (punctualIrradiance(light, vis, x, n) == Rgb(0.0) ? shadowed : lit) = true;
      if (lit && shadowed) return true;
    }
  return false;
}


double lightFlux(const PunctualLight& light, double scene_area) {
  const double i = luminance(light.intensity);
  switch (light.type) {
    case LightType::point: return 4.0 * std::numbers::pi * i;
    case LightType::spot: return 2.0 * std::numbers::pi * (1.0 - std::cos(light.outer_cone)) * i;
    case LightType::directional: return 0.5 * i * scene_area;
    case LightType::photometric: return light.distribution ? i * light.distribution->integratedLumens() : 0.0;
  }
  return 0.0;
}

}  // namespace

void DirectPass::refine(uint32_t surface, int32_t element, const Pieces& pieces,
                                  const DirectSource& source, double eps, int depth) {
  const Surface& s = mesh_.solution.surfaces[surface];
  const Frame& f = mesh_.polygons[s.polygon].frame;
  SurfaceHierarchy& h = mesh_.solution.hierarchies[surface];
  const FrameRect rect = rectOf(h.elements[element]);
  const int order = basisQuadratureOrder(h.basis, mesh_.options.receiver_quadrature);
  const auto points = receiverPoints(f, rect, order, pieces);
  std::vector<Rgb> irradiance(points.size(), Rgb(0.0)), unshadowed(points.size(), Rgb(0.0));
  bool lit = false, shadowed = false;
  for (size_t q = 0; q < points.size(); ++q) {
    if (!points[q].inside) continue;
    const DirectSample d = sampleDirect(source, mesh_.vis, points[q].x, s.normal);
    lit = lit || d.lit;
    shadowed = shadowed || d.shadowed;
    irradiance[q] = d.e;
    unshadowed[q] = d.unshadowed;
  }
  fillOutside(points, irradiance);
  fillOutside(points, unshadowed);
  Rgb mean(0.0), unshadowed_mean(0.0);
  std::vector<double> values;
  values.reserve(points.size());
  for (size_t q = 0; q < points.size(); ++q) {
    mean += points[q].w * irradiance[q];
    unshadowed_mean += points[q].w * unshadowed[q];
    values.push_back(luminance(irradiance[q]));
  }
  double spread = 0.0;
  if (h.basis == BasisKind::haar) {
    double variance = 0.0;
    for (size_t i = 0; i < points.size(); ++i) variance += points[i].w * std::pow(values[i] - luminance(mean), 2);
    spread = std::sqrt(variance);
  } else {
    spread = projectionError(h.basis, order, values, projectSamples(h.basis, order, values));
  }
  const double area = rectArea(f, rect);
  double error = area * spread;
  if (lit && shadowed) error = std::max(error, area * luminance(mean));
  // A frozen mesh (refine_mesh false, or the memory budget reached) still descends into the children it has.
  const bool can_split = (mesh_.meshGrows() || !h.elements[element].isLeaf()) &&
                         h.elements[element].coverage > 0.0 && rectMaxEdge(f, rect) > mesh_.min_size * mesh_.direct_coarsening &&
                         depth < kMaxDepth;
  if (can_split && source.light && lit != shadowed && error <= eps && (lit || source.hit_by_light_rays) &&
      probesPartialShadow(*source.light, mesh_.vis, f, rect, s.normal, kShadowProbeSpacing * mesh_.min_size * mesh_.direct_coarsening))
    // What the light would give the element unblocked: an element whose Gauss points are all in
    // shadow has a mean of 0 and kept the lit patch the probes found (light through a door onto
    // the next room's floor: 2.7% of it was lost).
    error = std::max(error, area * luminance(unshadowed_mean));
  if ((error > eps && can_split) ||
      (!h.elements[element].isLeaf() && spread > kDepositSpread * luminance(mean))) {
    const std::vector<Pieces> children = h.elements[element].isLeaf()
                                             ? splitElement(h, element, f, pieces, mesh_.options.strip_aspect)
                                             : childPieces(h, element, pieces);
    const int32_t first = h.elements[element].first_child;
    for (size_t c = 0; c < children.size(); ++c)
      refine(surface, first + static_cast<int32_t>(c), children[c], source, eps, depth + 1);
    return;
  }
  if (h.basis == BasisKind::haar)
    h.elements[element].gathered += mean;
  else
    h.addCoeffs(element, Field::gathered, projectSamples(h.basis, order, irradiance));
}

size_t DirectPass::run() {
  double scene_area = 0.0;
  for (const auto& p : mesh_.polygons) scene_area += p.area;
  const size_t n = mesh_.solution.surfaces.size();
  // Each light's rays first: a surface in another room is hidden from it, and its Gauss points'
  // shadow rays and the probes after them (73 rays a pair) were most of a large building's
  // direct pass (lights × surfaces: the million-triangle building's 4,172 lights over its
  // surfaces ran 23 minutes without finishing).
  const LightCulling culling(mesh_.scene, mesh_.polygons, mesh_.solution, mesh_.vis);
  std::atomic<size_t> pairs{0};
  const auto lightSurface = [&](size_t si) {
    // A coarser direct pass (the memory budget): twice the element size, four times the error.
    const double coarsening2 = mesh_.direct_coarsening * mesh_.direct_coarsening;
    const Surface& s = mesh_.solution.surfaces[si];
    bool touched = false;
    for (const ReachingLight reach : culling.reaching(static_cast<uint32_t>(si))) {
      const PunctualLight& light = mesh_.scene.lights[reach.light];
      pairs.fetch_add(1, std::memory_order_relaxed);
      // Direct light is most of what a lightmap shows and needs no links: it gets a
      // tenth of the shooting tolerance.
      const double eps = kDirectTolerance * coarsening2 * s.tolerance * lightFlux(light, scene_area);
      refine(static_cast<uint32_t>(si), 0, mesh_.root_pieces[s.polygon], {&light, nullptr, reach.hit}, eps, 0);
      touched = true;
    }
    // The sky reaches every surface that does not face straight down (through openings).
    if (mesh_.scene.sky && glm::dot(mesh_.solution.surfaces[si].normal, mesh_.scene.sky->up) > -1.0 + 1e-9) {
      const double eps = kDirectTolerance * coarsening2 * mesh_.solution.surfaces[si].tolerance * 0.5 *
                         mesh_.scene.sky->horizontalIlluminance() * scene_area;
      refine(static_cast<uint32_t>(si), 0, mesh_.root_pieces[mesh_.solution.surfaces[si].polygon], {nullptr, &*mesh_.scene.sky}, eps, 0);
      touched = true;
    }
    if (touched) {
      pushPull(mesh_.solution.hierarchies[si], mesh_.solution.surfaces[si].reflectance);
      mesh_.markDirty(static_cast<uint32_t>(si));
    }
  };
  // Under a memory budget the pass runs in fixed blocks of surfaces, the mesh measured between
  // them. A first pass over the limit starts again from the roots with the refinement coarser
  // (a uniformly coarser mesh, rather than fine surfaces first and root elements after); the
  // last try lights every surface and freezes the mesh where the limit is reached.
  const bool limited = mesh_.mesh_byte_limit != std::numeric_limits<size_t>::max();
  const bool restartable = limited && mesh_.meshElements() == n;
  // Paged, a block's hierarchies are pinned while it is lit: a small block keeps the working set
  // near the limit (the answer does not depend on the block unless the mesh is limited too).
  // What a surface grows to is known only once it is lit, so the paged block starts at two
  // surfaces and doubles (up to kPagedDirectBlock) while the blocks lit leave the cache within
  // its limit, halving when one does not; it never holds more than fits by the sizes so far.
  const size_t block = limited ? kDirectBlock : mesh_.pager.enabled() ? kPagedDirectBlock : std::max<size_t>(n, 1);
  size_t paged_block = 2;
  for (int attempt = 0;; ++attempt) {
    const bool last_try = !restartable || attempt == kMaxDirectCoarsenings;
    bool over = false;
    for (size_t begin = 0, end = 0; begin < n && !over; begin = end) {
      if (last_try) mesh_.freezeMeshOverLimit();
      end = std::min(n, begin + block);
      if (mesh_.pager.enabled())
        end = mesh_.pager.blockEndOfRange(static_cast<uint32_t>(begin), static_cast<uint32_t>(std::min(end, begin + paged_block)));
      for (size_t si = begin; si < end; ++si) mesh_.pager.pin(static_cast<uint32_t>(si));
      tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 1), [&](const tbb::blocked_range<size_t>& range) {
        for (size_t si = range.begin(); si != range.end(); ++si) lightSurface(si);
      });
      mesh_.pager.release();
      if (mesh_.pager.enabled())
        paged_block = mesh_.pager.residentAtLastRelease() <= mesh_.pager.limit() ? std::min(2 * paged_block, kPagedDirectBlock)
                                                                        : std::max<size_t>(paged_block / 2, 1);
      over = !last_try && mesh_.meshBytes() >= mesh_.mesh_byte_limit;
    }
    if (!over) break;
    for (uint32_t si = 0; si < n; ++si)
      mesh_.solution.hierarchies[si] = makeHierarchy(mesh_.polygons[mesh_.solution.surfaces[si].polygon], mesh_.solution.surfaces[si].basis);
    mesh_.pager.adoptAll();
    mesh_.resetToEmission();
    pairs = 0;
    mesh_.direct_coarsening *= 2.0;
  }
  mesh_.freezeMeshOverLimit();
  return pairs.load();
}

}  // namespace rad
