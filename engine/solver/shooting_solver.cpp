#include "engine/solver/shooting_solver.h"

#include "engine/core/memory.h"
#include "engine/core/sampling.h"
#include "engine/kernel/form_factor.h"
#include "engine/kernel/gauss_legendre.h"
#include "engine/scene/luminaire.h"
#include "engine/solver/emitter_samples.h"
#include "engine/solver/hierarchy.h"
#include "engine/solver/sky_light.h"

#include <nlohmann/json.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rad {
namespace {

constexpr int kMaxDepth = 24;
// Relative spread of a transfer over an element above which it is evaluated on the
// element's existing children rather than deposited as one average.
constexpr double kDepositSpread = 1e-3;
constexpr int kNearFieldQuadrature = 6;
// On an element the polygon only partly covers, a deposit is the mean over the Gauss points
// inside: each shooter's set must be the same, or the deposits into it do not add up to what
// the kernels give pointwise (with order 6 from the near walls and 3 from the far ones, a
// corner leaf a quarter covered read 2.7% high in the furnace). One odd order serves every
// shooter there: 5 held the sliver and T-junction furnaces' leaves within 2% where 4 did not.
constexpr int kPartialElementQuadrature = 5;
// Clear shadow rays let a pair's parts skip their own rays when the two elements' diameters add
// up to less than this fraction of the distance between them.
constexpr double kClearShaftRatio = 0.5;
// A varying shooter emits from its Gauss sub-cells toward receivers closer than this many times
// the two elements' diameters summed; farther ones receive its mean, emitted uniformly.
constexpr double kSubCellDistance = 2.0;
constexpr double kDirectTolerance = 0.1;
// Rays each punctual light casts over the sphere to find the surfaces it can see, and how many
// of their solid angles a surface must fill for one that none of them met to count as hidden.
constexpr int kLightRays = 16384;
constexpr double kHiddenSolidAngleRays = 16.0;
// Surfaces the direct pass lights between two looks at the memory budget.
constexpr size_t kDirectBlock = 256;
// ... when paged (ShootingSolver::directPass, resetToEmission).
constexpr size_t kPagedDirectBlock = 16;
// How many times a direct pass over the memory budget starts again, each time coarser.
constexpr int kMaxDirectCoarsenings = 4;
// A partly hidden deposit is re-traced through the penumbra grid only when its visibility error
// bound exceeds this share of the oracle's tolerance. Measured (classroom, default options):
// 55% of all deposits are partly hidden, 94% of those have a bound below 1% of the tolerance,
// and re-tracing them cast 227 M of the solve's 338 M rays; every partly hidden deposit of the
// penumbra test has a bound above 1% of it.
constexpr double kPenumbraRetraceShare = 1e-2;
// Unshot powers closer than this relative difference count as equal when choosing the shooter.
constexpr double kShooterTie = 1e-9;
// The largest form-factor deficit of an enclosed shooter taken for quadrature error and
// restored. An opening that takes a share p of the shooter's light escapes all 2048 discovery
// rays with probability (1 − p)^2048: 13% at p = 1e-3, 2e-9 at p = 1e-2. A deficit this large
// with no ray escaping is the quadrature's; the worst an unseen opening costs is about 0.1%.
constexpr double kClosureDeficit = 1e-2;
// Closes an enclosed surface's links record (no surface has this index).
constexpr uint32_t kEnclosedMark = 0xFFFFFFFFu;
// Shadow probes on an element whose quadrature points all agree on visibility: a blocker
// between the points (a box's shadow on a floor element metres wide) would go unseen. At
// least 8 per axis, spaced at most this many minimum element sizes apart, at most 64.
constexpr int kMinShadowProbes = 8;
constexpr int kMaxShadowProbes = 64;
constexpr double kShadowProbeSpacing = 6.0;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct QuadPoint {
  Vec3 x;
  double w;
  bool inside = true;  // in the element's pieces: outside, the irradiance is not sampled
};

// The receiver's Gauss points over its frame rectangle. A point outside the polygon (a
// triangle's frame reaches behind the walls beside it) is marked and takes the mean of the
// points inside (fillOutside): the element's mean is then the polygon part's own, and a
// polynomial basis sees the function extended by a constant rather than by the dark outside.
std::vector<QuadPoint> receiverPoints(const Frame& f, const FrameRect& r, int n, const Pieces& pieces) {
  const GaussRule g = gaussLegendre(n);
  const bool full = coversRect(pieces, r);
  std::vector<QuadPoint> points;
  points.reserve(static_cast<size_t>(n * n));
  bool any_inside = false;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double s = r.s0 + g.nodes[i] * (r.s1 - r.s0);
      const double t = r.t0 + g.nodes[j] * (r.t1 - r.t0);
      const bool inside = full || insidePieces(pieces, {s, t});
      any_inside = any_inside || inside;
      points.push_back({f.point(s, t), g.weights[i] * g.weights[j], inside});
    }
  if (!any_inside && !pieces.empty()) {
    // A sliver between the Gauss points: its largest piece's centroid stands for it.
    const auto largest = std::max_element(pieces.begin(), pieces.end(), [](const auto& a, const auto& b) {
      return std::abs(signedArea(a)) < std::abs(signedArea(b));
    });
    const Vec2 c = centroid(*largest);
    points.front().x = f.point(c.x, c.y);
    points.front().inside = true;
  }
  return points;
}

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

double rectDiameter(const Frame& f, const FrameRect& r) {
  return glm::length((r.s1 - r.s0) * f.u + (r.t1 - r.t0) * f.v);
}
double rectArea(const Frame& f, const FrameRect& r) { return (r.s1 - r.s0) * (r.t1 - r.t0) * f.area(); }
double rectMaxEdge(const Frame& f, const FrameRect& r) {
  return std::max((r.s1 - r.s0) * glm::length(f.u), (r.t1 - r.t0) * glm::length(f.v));
}

double formFactorToPieces(const Vec3& x, const Vec3& n, const std::vector<std::vector<Vec3>>& world,
                          const Vec3& emitter_normal) {
  double f = 0.0;
  for (const auto& piece : world) f += pointPolygonFormFactor(x, n, piece, emitter_normal);
  return std::min(f, 1.0);
}

double rangeWindow(const PunctualLight& light, double distance) {
  if (light.range <= 0.0) return 1.0;
  const double r = distance / light.range;
  return std::clamp(1.0 - r * r * r * r, 0.0, 1.0);
}

std::vector<std::byte> toBytes(const void* data, size_t size) {
  std::vector<std::byte> bytes(size);
  if (size) std::memcpy(bytes.data(), data, size);
  return bytes;
}

}  // namespace

Rgb lightIrradianceUnshadowed(const PunctualLight& light, const Vec3& x, const Vec3& n) {
  if (light.type == LightType::directional) {
    return light.intensity * std::max(0.0, -glm::dot(light.direction, n));
  }
  const Vec3 d = x - light.position;
  const double d2 = glm::dot(d, d);
  if (!(d2 > 0.0)) return Rgb(0.0);
  const double dist = std::sqrt(d2);
  const Vec3 dir = d / dist;
  const double cos_r = -glm::dot(n, dir);
  if (cos_r <= 0.0) return Rgb(0.0);
  return lightIntensityToward(light, dir) * (rangeWindow(light, dist) * cos_r / d2);
}

Rgb punctualIrradiance(const PunctualLight& light, const Visibility& vis, const Vec3& x,
                       const Vec3& n) {
  const Rgb e = lightIrradianceUnshadowed(light, x, n);
  if (e == Rgb(0.0)) return e;
  const Vec3 from = x + vis.epsilon() * n;
  const bool shadowed = light.type == LightType::directional ? vis.occludedToward(from, -light.direction)
                                                             : vis.occluded(from, light.position);
  return shadowed ? Rgb(0.0) : e;
}

// One source of the direct pass: a punctual light or the sky.
struct DirectSource {
  const PunctualLight* light = nullptr;
  const OvercastSky* sky = nullptr;
  // The light's own rays met the surface (ShootingSolver::surfacesLightRaysHit): where they did
  // not and every Gauss point is in shadow, no grid of probes looks for a lit patch.
  bool hit_by_light_rays = true;
};

namespace {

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

}  // namespace

// A Gauss sub-cell of a shooter whose unshot radiosity varies over it: the polynomial's value
// at the cell's Gauss point, emitted uniformly from the cell's part of the polygon. The cells'
// widths are the Gauss weights, so a constant kernel receives exactly the polynomial's mean.
struct ShooterCell {
  Rgb value{0.0};
  double area = 0.0;  // m², the cell's part of the polygon
  std::vector<std::vector<Vec3>> world;
};

struct ShooterNode {
  FrameRect rect;
  int32_t element = -1;  // the real element, or -1 below the hierarchy's leaves
  int32_t source = 0;    // the real element whose unshot radiosity it carries
  Rgb unshot{0.0};       // the mean
  Coeffs coeffs{};       // the unshot polynomial in the shooter's basis
  Pieces pieces;
  std::vector<std::vector<Vec3>> world;
  std::vector<Vec3> samples;
  std::vector<ShooterCell> cells;  // empty: the node emits its mean uniformly
};

namespace {

// Higher coefficients below this fraction of the mean leave a shooter uniform: the emission,
// and variations whose weighting by the kernel changes a transfer by less than this fraction.
constexpr double kUniformShooter = 1e-3;

bool varies(BasisKind basis, const Coeffs& c) {
  const double mean = std::max({std::abs(c[0].r), std::abs(c[0].g), std::abs(c[0].b)});
  for (int k = 1; k < basisSize(basis); ++k)
    if (std::max({std::abs(c[k].r), std::abs(c[k].g), std::abs(c[k].b)}) > kUniformShooter * mean) return true;
  return false;
}

std::vector<ShooterCell> shooterCells(const Frame& f, const FrameRect& rect, const Pieces& pieces, BasisKind basis,
                                      const Coeffs& c) {
  std::vector<ShooterCell> cells;
  const int order = basisOrder(basis);
  const GaussRule g = gaussLegendre(order);
  std::array<double, kMaxBasisOrder + 1> edge{};
  for (int i = 0; i < order; ++i) edge[i + 1] = edge[i] + g.weights[i];
  edge[order] = 1.0;
  for (int i = 0; i < order; ++i)
    for (int j = 0; j < order; ++j) {
      const FrameRect r{rect.s0 + edge[i] * (rect.s1 - rect.s0), rect.t0 + edge[j] * (rect.t1 - rect.t0),
                        rect.s0 + edge[i + 1] * (rect.s1 - rect.s0), rect.t0 + edge[j + 1] * (rect.t1 - rect.t0)};
      const Pieces p = clipPieces(pieces, r.s0, r.t0, r.s1, r.t1);
      if (p.empty()) continue;
      ShooterCell cell;
      // A projection can undershoot below zero near a sharp edge; negative light is not shot.
      cell.value = glm::max(evaluate(basis, c, g.nodes[i], g.nodes[j]), Rgb(0.0));
      cell.area = piecesArea(p) * f.area();
      for (const auto& piece : p) cell.world.push_back(toWorld(f, piece));
      cells.push_back(std::move(cell));
    }
  return cells;
}

// What a polynomial shooter node emits, made to equal the flux its leaves hold on the polygon
// (`flux`): a parent's polynomial is the projection of its children's over the whole frame
// rectangle, and Gauss cells clipped to a polygon's edge integrate it only approximately;
// without this a shot from a triangle or a concave polygon loses a few percent of its light.
void matchFlux(ShooterNode& node, const Frame& f, const Rgb& flux) {
  const Rgb target = glm::max(flux, Rgb(0.0));
  if (node.cells.empty()) {
    const double area = piecesArea(node.pieces) * f.area();
    if (area > 0.0) node.unshot = target / area;
    return;
  }
  Rgb emitted(0.0);
  for (const ShooterCell& cell : node.cells) emitted += cell.value * cell.area;
  for (ShooterCell& cell : node.cells)
    for (int k = 0; k < 3; ++k) cell.value[k] = emitted[k] > 0.0 ? cell.value[k] * target[k] / emitted[k] : 0.0;
  node.unshot = target / std::max(piecesArea(node.pieces) * f.area(), 1e-300);
}

// `subtree`: subtreeUnshotFlux of the shooter (empty for Haar, whose means are exact on the
// polygon already).
ShooterNode makeShooterNode(const Frame& f, const Vec3& normal, double eps, FrameRect rect, int32_t element,
                            BasisKind basis, const Coeffs& coeffs, Pieces pieces, const std::vector<Rgb>& subtree) {
  ShooterNode node;
  node.rect = rect;
  node.element = element;
  node.source = std::max(element, 0);
  node.unshot = coeffs[0];
  node.coeffs = coeffs;
  node.pieces = std::move(pieces);
  for (const auto& p : node.pieces) node.world.push_back(toWorld(f, p));
  node.samples = emitterSamples(f, rect, node.pieces, normal, eps);
  if (basis != BasisKind::haar && varies(basis, coeffs))
    node.cells = shooterCells(f, rect, node.pieces, basis, coeffs);
  if (basis != BasisKind::haar && !subtree.empty()) {
    Rgb flux(0.0);
    if (element >= 0) {
      flux = subtree[element];
    } else {
      // Below the leaves: the pushed polynomial over this part of the polygon, exactly.
      const BasisValues m = coveredMoments(basis, rect, node.pieces);
      for (int k = 0; k < basisSize(basis); ++k) flux += m[k] * coeffs[k];
      flux *= (rect.s1 - rect.s0) * (rect.t1 - rect.t0) * f.area();
    }
    matchFlux(node, f, flux);
  }
  return node;
}

std::vector<ShooterNode> shooterChildren(const ShooterNode& node, const SurfaceHierarchy& h, const Frame& f,
                                         const Vec3& normal, double eps, double strip_aspect,
                                         const std::vector<Rgb>& subtree) {
  std::vector<ShooterNode> children;
  if (node.element >= 0 && !h.elements[node.element].isLeaf()) {
    const Element& e = h.elements[node.element];
    for (int32_t c = 0; c < e.child_count; ++c) {
      const Element& child = h.elements[e.first_child + c];
      Pieces p = clipPieces(node.pieces, child.s0, child.t0, child.s1, child.t1);
      if (p.empty() || luminance(child.unshot) <= 0.0) continue;
      children.push_back(makeShooterNode(f, normal, eps, rectOf(child), e.first_child + c, h.basis,
                                         h.coeffs(e.first_child + c, Field::unshot), std::move(p), subtree));
    }
    return children;
  }
  for (const FrameRect& r : childRects(node.rect, f, strip_aspect)) {
    Pieces p = clipPieces(node.pieces, r.s0, r.t0, r.s1, r.t1);
    if (p.empty()) continue;
    const Coeffs c = h.basis == BasisKind::haar ? node.coeffs : Transfer(h.basis, node.rect, r).push(node.coeffs);
    children.push_back(makeShooterNode(f, normal, eps, r, -1, h.basis, c, std::move(p), subtree));
    children.back().source = node.source;
  }
  return children;
}

// Spread of the unshot radiosity among a shooter element's real children (luminance).
double unshotSpread(const ShooterNode& node, const SurfaceHierarchy& h) {
  if (node.element < 0 || h.elements[node.element].isLeaf()) return 0.0;
  const Element& e = h.elements[node.element];
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (int32_t c = 0; c < e.child_count; ++c) {
    const Element& child = h.elements[e.first_child + c];
    if (child.coverage <= 0.0) continue;
    lo = std::min(lo, luminance(child.unshot));
    hi = std::max(hi, luminance(child.unshot));
  }
  return hi > lo ? hi - lo : 0.0;
}

}  // namespace

ShootingSolver::ShootingSolver(const Scene& scene, const std::vector<Polygon>& polygons,
                               const Visibility& visibility, storage::ElementStore& store,
                               const BakeOptions& options)
    : scene_(scene), polygons_(polygons), vis_(visibility), store_(store), options_(options),
      pager_(solution_, polygons, store, dirty_, options.meshCacheBytes()) {
  min_size_ = options.min_element_size > 0.0 ? options.min_element_size : scene.diagonal() / 400.0;
  solution_.surface_of.assign(polygons.size(), {-1, -1});
  for (uint32_t pi = 0; pi < polygons.size(); ++pi) {
    const Polygon& p = polygons[pi];
    const Material& m = scene.materials[p.material];
    for (int side = 0; side < (m.double_sided ? 2 : 1); ++side) {
      Surface s;
      s.polygon = pi;
      s.back = side == 1;
      s.normal = side == 1 ? -p.normal : p.normal;
      s.reflectance = m.reflectance;
      s.exitance = std::numbers::pi * m.luminance;
      const Region& region = scene.regions.at(p.region);
      s.basis = region.basis.value_or(options.basis);
      s.lightmap = region.bake;
      s.tolerance = region.tolerance.value_or(options.oracle_tolerance);
      solution_.surface_of[pi][side] = static_cast<int32_t>(solution_.surfaces.size());
      solution_.surfaces.push_back(s);
      SurfaceHierarchy h = makeHierarchy(p, s.basis);
      rad::resetToEmission(h, s.exitance);
      solution_.hierarchies.push_back(std::move(h));
    }
    root_pieces_.push_back(polygonPieces(p));
  }
  links_.resize(solution_.surfaces.size());
  links_known_.assign(solution_.surfaces.size(), false);
  enclosed_.assign(solution_.surfaces.size(), 0);
  // Resumed, the checkpoint's hierarchies are the solution and these fresh roots stand in for
  // them until it is read: an eviction before then (a budget's cache limit is set first) must
  // drop a root, not put it over the refined hierarchy in the store.
  dirty_.assign(solution_.surfaces.size(), options.resume && hasCheckpoint() ? 0 : 1);
  changed_.assign(solution_.surfaces.size(), 0);
  if (options.links == LinkPolicy::all)
    for (const Surface& s : solution_.surfaces)
      if (s.basis != BasisKind::haar)
        throw InputError("--links all keeps Haar kernels only: surfaces in the " + std::string(basisName(s.basis)) +
                         " basis need --links top or none");
  kept_.resize(solution_.surfaces.size());
  kept_known_.assign(solution_.surfaces.size(), false);
  pager_.adoptAll();
}

void ShootingSolver::setSurfaceBasis(uint32_t surface, BasisKind basis) {
  Surface& s = solution_.surfaces[surface];
  s.basis = basis;
  SurfaceHierarchy h = makeHierarchy(polygons_[s.polygon], basis);
  rad::resetToEmission(h, s.exitance);
  solution_.hierarchies[surface] = std::move(h);
  pager_.adoptAll();
}

void ShootingSolver::loadHierarchies() {
  if (pager_.enabled()) {
    // Paged in as the solve asks for them; read once here for their counts (and to check them).
    pager_.reloadFromStore();
    return;
  }
  for (uint32_t s = 0; s < solution_.hierarchies.size(); ++s) {
    solution_.hierarchies[s] = readStoredHierarchy(store_, s, solution_.surfaces[s].basis);
    dirty_[s] = 0;  // as the store has it
  }
}

size_t ShootingSolver::meshElements() const {
  if (tallies_.live) return currentTallies().element_total;
  size_t n = 0;
  for (uint32_t s = 0; s < solution_.hierarchies.size(); ++s) n += pager_.elementCount(s);
  return n;
}


bool ShootingSolver::lightCanReach(const PunctualLight& light, uint32_t surface) const {
  const Surface& s = solution_.surfaces[surface];
  return lightCanReachSide(light, polygons_[s.polygon].frame, s.normal);
}

void ShootingSolver::directRefine(uint32_t surface, int32_t element, const Pieces& pieces,
                                  const DirectSource& source, double eps, int depth) {
  const Surface& s = solution_.surfaces[surface];
  const Frame& f = polygons_[s.polygon].frame;
  SurfaceHierarchy& h = solution_.hierarchies[surface];
  const FrameRect rect = rectOf(h.elements[element]);
  const int order = basisQuadratureOrder(h.basis, options_.receiver_quadrature);
  const auto points = receiverPoints(f, rect, order, pieces);
  std::vector<Rgb> irradiance(points.size(), Rgb(0.0)), unshadowed(points.size(), Rgb(0.0));
  bool lit = false, shadowed = false;
  for (size_t q = 0; q < points.size(); ++q) {
    if (!points[q].inside) continue;
    const DirectSample d = sampleDirect(source, vis_, points[q].x, s.normal);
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
  const bool can_split = (meshGrows() || !h.elements[element].isLeaf()) &&
                         h.elements[element].coverage > 0.0 && rectMaxEdge(f, rect) > min_size_ * direct_coarsening_ &&
                         depth < kMaxDepth;
  if (can_split && source.light && lit != shadowed && error <= eps && (lit || source.hit_by_light_rays) &&
      probesPartialShadow(*source.light, vis_, f, rect, s.normal, kShadowProbeSpacing * min_size_ * direct_coarsening_))
    // What the light would give the element unblocked: an element whose Gauss points are all in
    // shadow has a mean of 0 and kept the lit patch the probes found (light through a door onto
    // the next room's floor: 2.7% of it was lost).
    error = std::max(error, area * luminance(unshadowed_mean));
  if ((error > eps && can_split) ||
      (!h.elements[element].isLeaf() && spread > kDepositSpread * luminance(mean))) {
    const std::vector<Pieces> children = h.elements[element].isLeaf()
                                             ? splitElement(h, element, f, pieces, options_.strip_aspect)
                                             : childPieces(h, element, pieces);
    const int32_t first = h.elements[element].first_child;
    for (size_t c = 0; c < children.size(); ++c)
      directRefine(surface, first + static_cast<int32_t>(c), children[c], source, eps, depth + 1);
    return;
  }
  if (h.basis == BasisKind::haar)
    h.elements[element].gathered += mean;
  else
    h.addCoeffs(element, Field::gathered, projectSamples(h.basis, order, irradiance));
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

std::vector<uint32_t> ShootingSolver::surfacesLightRaysHit(const PunctualLight& light) const {
  std::vector<uint32_t> hit;
  for (int k = 0; k < kLightRays; ++k) {
    const uint64_t i = static_cast<uint64_t>(k) + 1;
    const double z = 1.0 - 2.0 * radicalInverse(i, 2), phi = 2.0 * std::numbers::pi * radicalInverse(i, 3);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Vec3 dir(r * std::cos(phi), r * std::sin(phi), z);
    if (const auto h = vis_.intersect(light.position, dir, vis_.epsilon(), std::numeric_limits<double>::infinity()))
      appendSurfacesAt(solution_, polygons_, *h, hit);
  }
  std::sort(hit.begin(), hit.end());
  hit.erase(std::unique(hit.begin(), hit.end()), hit.end());
  return hit;
}

namespace {

// Where a surface is, for the direct pass's culling: its area-weighted centre and the radius
// about it that holds every vertex.
struct SurfaceBounds {
  Vec3 centre{0.0};
  double radius = 0.0;
};

SurfaceBounds boundsOf(const Polygon& p, const Scene& scene) {
  SurfaceBounds b;
  double area = 0.0;
  for (uint32_t ti : p.triangles) {
    const Triangle& t = scene.triangles[ti];
    b.centre += t.area() * (t.p[0] + t.p[1] + t.p[2]) / 3.0;
    area += t.area();
  }
  if (area > 0.0) b.centre /= area;
  for (uint32_t ti : p.triangles)
    for (const Vec3& v : scene.triangles[ti].p) b.radius = std::max(b.radius, glm::length(v - b.centre));
  return b;
}

// Farther from the light than twice its radius: the surface lies in a cone of 30° about its
// centre's direction, and area × cos / d² stands for its solid angle.
bool farFromLight(const PunctualLight& light, const SurfaceBounds& b) {
  return glm::length(b.centre - light.position) > 2.0 * b.radius;
}

// A far surface filling at least kHiddenSolidAngleRays of the light's rays' solid angles: one
// so large that none of them met it is hidden from the light.
bool fillsManyLightRays(const PunctualLight& light, const SurfaceBounds& b, double area, const Vec3& normal) {
  const Vec3 to = b.centre - light.position;
  const double d = glm::length(to);
  const double solid_angle = area * std::abs(glm::dot(normal, to)) / (d * d * d);
  return solid_angle > kHiddenSolidAngleRays * 4.0 * std::numbers::pi / kLightRays;
}

}  // namespace

size_t ShootingSolver::directPass() {
  double scene_area = 0.0;
  for (const auto& p : polygons_) scene_area += p.area;
  const size_t n = solution_.surfaces.size();
  // Each light's rays first: a surface in another room is hidden from it, and its Gauss points'
  // shadow rays and the probes after them (73 rays a pair) were most of a large building's
  // direct pass (lights × surfaces: the million-triangle building's 4,172 lights over its
  // surfaces ran 23 minutes without finishing).
  std::vector<std::vector<uint32_t>> hit_by(scene_.lights.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, scene_.lights.size(), 1), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t li = range.begin(); li != range.end(); ++li)
      if (scene_.lights[li].type != LightType::directional) hit_by[li] = surfacesLightRaysHit(scene_.lights[li]);
  });
  std::vector<SurfaceBounds> bounds(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t si = range.begin(); si != range.end(); ++si)
      bounds[si] = boundsOf(polygons_[solution_.surfaces[si].polygon], scene_);
  });
  std::atomic<size_t> pairs{0};
  const auto lightSurface = [&](size_t si) {
    // A coarser direct pass (the memory budget): twice the element size, four times the error.
    const double coarsening2 = direct_coarsening_ * direct_coarsening_;
    const Surface& s = solution_.surfaces[si];
    bool touched = false;
    for (size_t li = 0; li < scene_.lights.size(); ++li) {
      const PunctualLight& light = scene_.lights[li];
      if (!lightCanReach(light, static_cast<uint32_t>(si))) continue;
      const bool hit = light.type == LightType::directional ||
                       std::binary_search(hit_by[li].begin(), hit_by[li].end(), static_cast<uint32_t>(si));
      // Far and missed by the light's rays: hidden when large enough for them to have met it,
      // or when small and the shadow ray to its centre is blocked too. A near surface they
      // missed still has its Gauss points looked at, without the probes.
      if (!hit && farFromLight(light, bounds[si]) &&
          (fillsManyLightRays(light, bounds[si], polygons_[s.polygon].area, s.normal) ||
           vis_.occluded(light.position, bounds[si].centre + vis_.epsilon() * s.normal)))
        continue;
      pairs.fetch_add(1, std::memory_order_relaxed);
      // Direct light is most of what a lightmap shows and needs no links: it gets a
      // tenth of the shooting tolerance.
      const double eps = kDirectTolerance * coarsening2 * s.tolerance * lightFlux(light, scene_area);
      directRefine(static_cast<uint32_t>(si), 0, root_pieces_[s.polygon], {&light, nullptr, hit}, eps, 0);
      touched = true;
    }
    // The sky reaches every surface that does not face straight down (through openings).
    if (scene_.sky && glm::dot(solution_.surfaces[si].normal, scene_.sky->up) > -1.0 + 1e-9) {
      const double eps = kDirectTolerance * coarsening2 * solution_.surfaces[si].tolerance * 0.5 *
                         scene_.sky->horizontalIlluminance() * scene_area;
      directRefine(static_cast<uint32_t>(si), 0, root_pieces_[solution_.surfaces[si].polygon], {nullptr, &*scene_.sky}, eps, 0);
      touched = true;
    }
    if (touched) {
      pushPull(solution_.hierarchies[si], solution_.surfaces[si].reflectance);
      markDirty(static_cast<uint32_t>(si));
    }
  };
  // Under a memory budget the pass runs in fixed blocks of surfaces, the mesh measured between
  // them. A first pass over the limit starts again from the roots with the refinement coarser
  // (a uniformly coarser mesh, rather than fine surfaces first and root elements after); the
  // last try lights every surface and freezes the mesh where the limit is reached.
  const bool limited = mesh_byte_limit_ != std::numeric_limits<size_t>::max();
  const bool restartable = limited && meshElements() == n;
  // Paged, a block's hierarchies are pinned while it is lit: a small block keeps the working set
  // near the limit (the answer does not depend on the block unless the mesh is limited too).
  // What a surface grows to is known only once it is lit, so the paged block starts at two
  // surfaces and doubles (up to kPagedDirectBlock) while the blocks lit leave the cache within
  // its limit, halving when one does not; it never holds more than fits by the sizes so far.
  const size_t block = limited ? kDirectBlock : pager_.enabled() ? kPagedDirectBlock : std::max<size_t>(n, 1);
  size_t paged_block = 2;
  for (int attempt = 0;; ++attempt) {
    const bool last_try = !restartable || attempt == kMaxDirectCoarsenings;
    bool over = false;
    for (size_t begin = 0, end = 0; begin < n && !over; begin = end) {
      if (last_try) freezeMeshOverLimit();
      end = std::min(n, begin + block);
      if (pager_.enabled())
        end = pager_.blockEndOfRange(static_cast<uint32_t>(begin), static_cast<uint32_t>(std::min(end, begin + paged_block)));
      for (size_t si = begin; si < end; ++si) pager_.pin(static_cast<uint32_t>(si));
      tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 1), [&](const tbb::blocked_range<size_t>& range) {
        for (size_t si = range.begin(); si != range.end(); ++si) lightSurface(si);
      });
      pager_.release();
      if (pager_.enabled())
        paged_block = pager_.residentAtLastRelease() <= pager_.limit() ? std::min(2 * paged_block, kPagedDirectBlock)
                                                                        : std::max<size_t>(paged_block / 2, 1);
      over = !last_try && meshBytes() >= mesh_byte_limit_;
    }
    if (!over) break;
    for (uint32_t si = 0; si < n; ++si)
      solution_.hierarchies[si] = makeHierarchy(polygons_[solution_.surfaces[si].polygon], solution_.surfaces[si].basis);
    pager_.adoptAll();
    resetToEmission();
    pairs = 0;
    direct_coarsening_ *= 2.0;
  }
  freezeMeshOverLimit();
  return pairs.load();
}

size_t ShootingSolver::meshBytes() const {
  size_t bytes = kept_bytes_;
  for (uint32_t s = 0; s < solution_.hierarchies.size(); ++s) bytes += pager_.modelledBytes(s);
  return bytes;
}

void ShootingSolver::recordMeshBudget(SolveStats& stats) const {
  stats.mesh_frozen_by_budget = mesh_frozen_;
  stats.mesh_frozen_at_elements = mesh_frozen_at_elements_;
  stats.direct_coarsening = direct_coarsening_;
}

void ShootingSolver::freezeMeshOverLimit() {
  if (mesh_frozen_ || mesh_byte_limit_ == std::numeric_limits<size_t>::max() || meshBytes() < mesh_byte_limit_) return;
  mesh_frozen_ = true;
  mesh_frozen_at_elements_ = meshElements();
}

void appendSurfacesAt(const Solution& solution, const std::vector<Polygon>& polygons, const RayHit& hit,
                      std::vector<uint32_t>& out) {
  const int side = hit.back ? 1 : 0;
  if (const int32_t s = solution.surface_of[hit.polygon][side]; s >= 0) out.push_back(static_cast<uint32_t>(s));
  // The ray may have met the hidden part of a polygon that smaller ones lie over, in the same
  // place: they are the surface there.
  for (const uint32_t over : polygons[hit.polygon].hidden_by)
    if (const int32_t s = solution.surface_of[over][side]; s >= 0) out.push_back(static_cast<uint32_t>(s));
}

ShootingSolver::DiscoveredLinks ShootingSolver::discoverLinks(uint32_t surface) const {
  const Surface& s = solution_.surfaces[surface];
  const Polygon& p = polygons_[s.polygon];
  std::vector<double> cdf;
  double total = 0.0;
  for (uint32_t ti : p.triangles) {
    total += scene_.triangles[ti].area();
    cdf.push_back(total);
  }
  Vec3 a, b;
  orthonormalBasis(s.normal, a, b);
  std::vector<uint32_t> seen;  // every hit's receiver, once per ray
  bool escaped = false;
  const int rays = std::max(16, options_.link_rays);
  for (int k = 0; k < rays; ++k) {
    const uint64_t i = static_cast<uint64_t>(k) + 1;
    const double pick = radicalInverse(i, 2) * total;
    const size_t t_index = std::min<size_t>(
        static_cast<size_t>(std::lower_bound(cdf.begin(), cdf.end(), pick) - cdf.begin()), cdf.size() - 1);
    const Triangle& tri = scene_.triangles[p.triangles[t_index]];
    const double r1 = std::sqrt(radicalInverse(i, 3)), r2 = radicalInverse(i, 5);
    const Vec3 origin = (1.0 - r1) * tri.p[0] + r1 * (1.0 - r2) * tri.p[1] + r1 * r2 * tri.p[2];
    const double u = radicalInverse(i, 7), phi = 2.0 * std::numbers::pi * radicalInverse(i, 11);
    const Vec3 dir = cosineDirection(a, b, s.normal, u, phi);
    const auto hit = vis_.intersect(origin + vis_.epsilon() * s.normal, dir, vis_.epsilon(),
                                    std::numeric_limits<double>::infinity());
    // To the sky, or onto a side that receives nothing.
    if (!hit || solution_.surface_of[hit->polygon][hit->back ? 1 : 0] < 0) escaped = true;
    if (hit) appendSurfacesAt(solution_, polygons_, *hit, seen);
  }
  std::erase(seen, surface);
  std::sort(seen.begin(), seen.end());
  DiscoveredLinks links;
  links.enclosed = !escaped;
  links.rays = static_cast<uint32_t>(rays);
  for (size_t i = 0; i < seen.size();) {
    size_t j = i;
    while (j < seen.size() && seen[j] == seen[i]) ++j;
    links.receivers.push_back(seen[i]);
    links.hits.push_back(static_cast<uint32_t>(j - i));
    i = j;
  }
  return links;
}

// A shooter's rays find the surfaces it sees with a probability of their solid angle, so a
// thin surface (a 1 mm strip along a room's corner, a desk's edge) escapes most other
// surfaces' rays; its own rays find the large surfaces around it. Exchange is mutual (F_ij A_i
// = F_ji A_j), so each list gets the surfaces whose rays found it: every surface's receivers,
// found before the first shot, whatever order the surfaces shoot in.
void ShootingSolver::findMutualLinks() {
  links_found_ = true;
  const auto n = static_cast<uint32_t>(solution_.surfaces.size());
  bool stored = true;
  for (uint32_t s = 0; s < n && stored; ++s) stored = store_.contains({storage::RecordKind::links, s});
  if (stored) return;
  std::vector<DiscoveredLinks> found(n);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 1), [&](const tbb::blocked_range<uint32_t>& range) {
    for (uint32_t s = range.begin(); s != range.end(); ++s) found[s] = discoverLinks(s);
  });
  std::vector<std::vector<uint32_t>> mutual(n);
  for (uint32_t s = 0; s < n; ++s)
    for (size_t k = 0; k < found[s].receivers.size(); ++k) {
      const uint32_t r = found[s].receivers[k];
      mutual[s].push_back(r);
      // r lights s through a share of s's sky about that of s's rays hitting it; below the
      // option's share the reverse link is left to r's own rays (each costs a transfer at every
      // shot of r: at 0.01 the classroom bake takes three times as long).
      if (found[s].hits[k] >= options_.mutual_link_share * found[s].rays) mutual[r].push_back(s);
    }
  for (uint32_t s = 0; s < n; ++s) {
    std::vector<uint32_t>& record = mutual[s];
    std::sort(record.begin(), record.end());
    record.erase(std::unique(record.begin(), record.end()), record.end());
    if (found[s].enclosed) record.push_back(kEnclosedMark);
    store_.put({storage::RecordKind::links, s}, toBytes(record.data(), record.size() * sizeof(uint32_t)));
  }
}

const std::vector<uint32_t>& ShootingSolver::linksOf(uint32_t surface) {
  if (!links_found_ && options_.mutual_link_share > 0.0) findMutualLinks();
  if (!links_known_[surface]) {
    const storage::RecordKey key{storage::RecordKind::links, surface};
    // The record is the receivers' indices, then kEnclosedMark when the surface is enclosed.
    if (auto bytes = store_.get(key)) {
      links_[surface].resize(bytes->size() / sizeof(uint32_t));
      std::memcpy(links_[surface].data(), bytes->data(), links_[surface].size() * sizeof(uint32_t));
      enclosed_[surface] = !links_[surface].empty() && links_[surface].back() == kEnclosedMark;
      if (enclosed_[surface]) links_[surface].pop_back();
    } else {
      DiscoveredLinks found = discoverLinks(surface);
      links_[surface] = std::move(found.receivers);
      enclosed_[surface] = found.enclosed;
      std::vector<uint32_t> record = links_[surface];
      if (found.enclosed) record.push_back(kEnclosedMark);
      store_.put(key, toBytes(record.data(), record.size() * sizeof(uint32_t)));
    }
    links_known_[surface] = true;
    total_links_ += links_[surface].size();
  }
  return links_[surface];
}

// What refine() counts, and where it keeps the interactions it deposits (nullptr: nowhere).
struct ShootingSolver::Interactions {
  size_t count = 0;
  std::vector<StoredLink>* kept = nullptr;
};

size_t linkBytes(const std::vector<ReceiverLinks>& links) {
  size_t bytes = links.capacity() * sizeof(ReceiverLinks);
  for (const auto& r : links) bytes += r.links.capacity() * sizeof(StoredLink);
  return bytes;
}

namespace {

// The transfer is about to be deposited while the shooter is partly hidden: its four shadow-ray
// samples give the visible share in quarters only, which is the penumbra's error once the
// elements are small. The deposit's visibility is taken again from a finer grid on the shooter.
void seePenumbraFinely(const Visibility& vis, const ShooterNode& shooter, const Frame& sf, const Vec3& shooter_normal,
                       BasisKind receiver_basis, const Vec3& receiver_normal, const std::vector<QuadPoint>& points,
                       const std::vector<double>& unoccluded_g, const std::vector<Rgb>& unoccluded_e,
                       std::vector<double>& g, std::vector<Rgb>& e, double& mean, BasisValues& projected, int order) {
  const std::vector<Vec3> samples =
      penumbraSamples(sf, shooter.rect, shooter.pieces, shooter_normal, vis.epsilon(), kPenumbraSamplesPerAxis);
  for (size_t q = 0; q < points.size(); ++q) {
    if (!points[q].inside || !(unoccluded_g[q] > 0.0)) continue;
    const double v = kernelWeightedVisibleFraction(vis, points[q].x + vis.epsilon() * receiver_normal, receiver_normal,
                                                   samples, shooter_normal);
    g[q] = unoccluded_g[q] * v;
    if (!e.empty()) e[q] = unoccluded_e[q] * v;
  }
  fillOutside(points, g);
  fillOutside(points, e);
  mean = 0.0;
  for (size_t q = 0; q < points.size(); ++q) mean += points[q].w * g[q];
  projected = BasisValues{};
  projected[0] = mean;
  if (receiver_basis != BasisKind::haar) projected = projectSamples(receiver_basis, order, g);
}

}  // namespace

void ShootingSolver::refine(const ShooterNode& shooter, uint32_t receiver, int32_t element,
                            const Pieces& pieces, double eps, int depth, Interactions& interactions,
                            bool unoccluded) {
  ++interactions.count;
  const Surface& rs = solution_.surfaces[receiver];
  const Frame& rf = polygons_[rs.polygon].frame;
  SurfaceHierarchy& rh = solution_.hierarchies[receiver];
  const Surface& ss = solution_.surfaces[shooter_surface_];
  const Frame& sf = polygons_[ss.polygon].frame;
  const SurfaceHierarchy& sh = solution_.hierarchies[shooter_surface_];

  const FrameRect rect = rectOf(rh.elements[element]);
  // Next to the shooter the kernel is near-singular: a higher-order rule keeps the
  // quadrature from overshooting the closed form there.
  const bool near_field = glm::length(rf.point(0.5 * (rect.s0 + rect.s1), 0.5 * (rect.t0 + rect.t1)) -
                                      sf.point(0.5 * (shooter.rect.s0 + shooter.rect.s1),
                                               0.5 * (shooter.rect.t0 + shooter.rect.t1))) <
                          0.5 * (rectDiameter(rf, rect) + rectDiameter(sf, shooter.rect));
  const int basic_order = basisQuadratureOrder(rs.basis, options_.receiver_quadrature);
  const int order = !coversRect(pieces, rect) ? std::max(basic_order, kPartialElementQuadrature)
                    : near_field              ? std::max(basic_order, kNearFieldQuadrature)
                                              : basic_order;
  const auto points = receiverPoints(rf, rect, order, pieces);
  const double b = luminance(shooter.unshot);
  if (!(b > 0.0)) return;
  // Far from the shooter the kernel is nearly constant over it, and the mean emitted uniformly
  // delivers the polynomial's flux: the sub-cells matter only close by.
  const double shooter_distance = glm::length(rf.point(0.5 * (rect.s0 + rect.s1), 0.5 * (rect.t0 + rect.t1)) -
                                              sf.point(0.5 * (shooter.rect.s0 + shooter.rect.s1),
                                                       0.5 * (shooter.rect.t0 + shooter.rect.t1)));
  const bool cells = !shooter.cells.empty() &&
                     shooter_distance < kSubCellDistance * (rectDiameter(sf, shooter.rect) + rectDiameter(rf, rect));
  // g: the received irradiance per unit of the shooter's mean unshot luminance; e: the received
  // irradiance itself where a varying shooter makes it more than unshot × g; unoccluded: g
  // without the shadow rays.
  std::vector<double> g(points.size(), 0.0), unoccluded_g(points.size(), 0.0);
  std::vector<Rgb> e(cells ? points.size() : 0, Rgb(0.0)), unoccluded_e(e);
  bool any_visible = false, any_blocked = false;
  for (size_t q = 0; q < points.size(); ++q) {
    if (!points[q].inside) continue;
    double f = 0.0;
    Rgb received(0.0);
    if (!cells) {
      f = formFactorToPieces(points[q].x, rs.normal, shooter.world, ss.normal);
    } else {
      for (const ShooterCell& cell : shooter.cells) {
        const double fc = formFactorToPieces(points[q].x, rs.normal, cell.world, ss.normal);
        received += fc * cell.value;
        f += fc * luminance(cell.value) / b;
      }
    }
    double v = 1.0;
    if (f > 0.0 && !unoccluded) {
      v = visibleFraction(vis_, points[q].x + vis_.epsilon() * rs.normal, rs.normal, shooter.samples);
      if (v > 0.0) any_visible = true;
      if (v < 1.0) any_blocked = true;
    }
    g[q] = f * v;
    unoccluded_g[q] = f;
    if (cells) {
      e[q] = received * v;
      unoccluded_e[q] = received;
    }
  }
  fillOutside(points, g);
  fillOutside(points, unoccluded_g);
  fillOutside(points, e);
  double mean = 0.0, unoccluded_mean = 0.0;
  for (size_t q = 0; q < points.size(); ++q) {
    mean += points[q].w * g[q];
    unoccluded_mean += points[q].w * unoccluded_g[q];
  }
  if (mean <= 0.0 && !any_visible && !any_blocked) return;  // nothing reaches this element
  // The Galerkin projection of the received function onto the receiver's basis, and the L2
  // error it leaves (for Haar: the spread about the mean).
  BasisValues projected{};
  projected[0] = mean;
  if (rs.basis != BasisKind::haar) projected = projectSamples(rs.basis, order, g);
  const double residual = projectionError(rs.basis, order, g, projected);
  const double area = rectArea(rf, rect);
  // The oracle: L2 projection error of the received energy, weighted by the power carried.
  const double error_receiver = b * area * residual;
  // Partial visibility, or every ray blocked from a shooter larger than the receiver: its parts'
  // own rays may see round the blocker (a penumbra that the parent's few samples call umbra).
  const bool hidden = !any_visible && any_blocked && rectDiameter(sf, shooter.rect) > rectDiameter(rf, rect);
  const double error_visibility = any_visible && any_blocked ? b * area * mean
                                  : hidden                   ? b * area * unoccluded_mean
                                                             : 0.0;
  const double error_source = area * mean * unshotSpread(shooter, sh);

  const bool receiver_splittable = (meshGrows() || !rh.elements[element].isLeaf()) &&
                                   rh.elements[element].coverage > 0.0 &&
                                   rectMaxEdge(rf, rect) > min_size_ && depth < kMaxDepth;
  const bool shooter_splittable = rectMaxEdge(sf, shooter.rect) > min_size_ && depth < kMaxDepth;
  const bool shooter_larger = rectDiameter(sf, shooter.rect) > rectDiameter(rf, rect);

  // Every shadow ray between the two was clear: the parts of this pair are taken as clear
  // too (a blocker smaller than the quadrature spacing can be missed; the oracle's
  // visibility term only sees what the rays saw). Only for a pair far apart for its size: the
  // rays between a large receiver and a close shooter fan out, and a blocker between them
  // (a plate between a lamp and the floor) slips through and its penumbra is never seen.
  const double separation = glm::length(rf.point(0.5 * (rect.s0 + rect.s1), 0.5 * (rect.t0 + rect.t1)) -
                                        sf.point(0.5 * (shooter.rect.s0 + shooter.rect.s1),
                                                 0.5 * (shooter.rect.t0 + shooter.rect.t1)));
  const bool narrow = rectDiameter(rf, rect) + rectDiameter(sf, shooter.rect) < kClearShaftRatio * separation;
  const bool clear = unoccluded || (any_visible && !any_blocked && narrow);
  auto refineShooter = [&] {
    for (const ShooterNode& child : shooterChildren(shooter, sh, sf, ss.normal, vis_.epsilon(), options_.strip_aspect, shooter_subtree_flux_))
      refine(child, receiver, element, pieces, eps, depth + 1, interactions, clear);
  };
  auto refineReceiver = [&] {
    const std::vector<Pieces> children = rh.elements[element].isLeaf()
                                             ? splitElement(rh, element, rf, pieces, options_.strip_aspect)
                                             : childPieces(rh, element, pieces);
    const int32_t first = rh.elements[element].first_child;
    for (size_t c = 0; c < children.size(); ++c)
      refine(shooter, receiver, first + static_cast<int32_t>(c), children[c], eps, depth + 1, interactions, clear);
  };

  if (error_source > eps && shooter.element >= 0 && !sh.elements[shooter.element].isLeaf())
    return refineShooter();
  if (std::max(error_receiver, error_visibility) > eps) {
    if (error_visibility > error_receiver && shooter_larger && shooter_splittable) return refineShooter();
    if (receiver_splittable) return refineReceiver();
    if (shooter_splittable && error_visibility > 0.0) return refineShooter();
  }
  // Elements below this one exist already (other shooters refined them). Where this
  // transfer varies across the element, evaluate it on those children instead of spreading
  // the average: every shooter then deposits on the same quadrature points, so the
  // transfers into a leaf sum to what the kernel gives there (exactly 1 in a closed room).
  if (!rh.elements[element].isLeaf() && residual > kDepositSpread * mean) {
    const std::vector<Pieces> children = childPieces(rh, element, pieces);
    const int32_t first = rh.elements[element].first_child;
    for (size_t c = 0; c < children.size(); ++c)
      refine(shooter, receiver, first + static_cast<int32_t>(c), children[c], eps, depth + 1, interactions, clear);
    return;
  }
  // The re-trace changes the deposit by less than the visibility error bound; where that bound
  // is a small share of the tolerance (most later, weaker shots in a furnished room), the four
  // samples are kept: the re-trace is then most of the solve's rays for no visible gain.
  if (any_visible && any_blocked && error_visibility > kPenumbraRetraceShare * eps)
    seePenumbraFinely(vis_, shooter, sf, ss.normal, rs.basis, rs.normal, points, unoccluded_g, unoccluded_e, g, e, mean,
                      projected, order);
  deposit(rh, element, order, shooter.unshot, projected, e);
  // --links all keeps the Haar kernel (the constructor refuses it with other bases).
  if (interactions.kept && mean > 0.0) interactions.kept->push_back({element, shooter.source, mean});
}

void ShootingSolver::deposit(SurfaceHierarchy& h, int32_t element, int order, const Rgb& unshot,
                             const BasisValues& projected, const std::vector<Rgb>& received) {
  if (!received.empty()) {
    h.addCoeffs(element, Field::gathered, projectSamples(h.basis, order, received));
    return;
  }
  if (h.basis == BasisKind::haar) {
    h.elements[element].gathered += unshot * projected[0];
    return;
  }
  Coeffs c{};
  for (int k = 0; k < h.functions(); ++k) c[k] = unshot * projected[k];
  h.addCoeffs(element, Field::gathered, c);
}

namespace {

void depositKept(const ReceiverLinks& kept, const SurfaceHierarchy& source, SurfaceHierarchy& receiver) {
  for (const StoredLink& l : kept.links)
    receiver.elements[l.receiver_element].gathered += source.elements[l.source_element].unshot * l.kernel;
}

// Receivers that nothing reached take no memory.
void dropEmpty(std::vector<ReceiverLinks>& links) {
  std::erase_if(links, [](const ReceiverLinks& r) { return r.links.empty(); });
  links.shrink_to_fit();
}

size_t linkCount(const std::vector<ReceiverLinks>& links) {
  size_t n = 0;
  for (const auto& r : links) n += r.links.size();
  return n;
}

}  // namespace

template <class Op>
void ShootingSolver::forReceiverBlocks(uint32_t shooter, const std::vector<uint32_t>& receivers,
                                       const ReceiverBlocks& blocks, Op&& op) {
  const bool one_block = blocks.size() == 1;
  for (const auto& [begin, end] : blocks) {
    for (size_t li = begin; li < end; ++li) pager_.pin(receivers[li]);
    tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 1), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t li = range.begin(); li != range.end(); ++li) op(li);
    });
    // One block stays pinned for the next sweep; more go out to the store as they are done.
    if (!one_block) pager_.releaseAllBut(shooter);
  }
}

double ShootingSolver::transfer(uint32_t shooter, const std::vector<uint32_t>& receivers,
                                const ReceiverBlocks& blocks, bool enclosed, double injected_flux,
                                const std::vector<ReceiverLinks>* kept, std::vector<ReceiverLinks>* keep,
                                SolveStats& stats) {
  shooter_surface_ = shooter;
  const Surface& ss = solution_.surfaces[shooter];
  const Frame& sf = polygons_[ss.polygon].frame;
  const SurfaceHierarchy& sh = solution_.hierarchies[shooter];
  const double shot_flux = luminance(unshotFlux(sh, sf));
  shooter_subtree_flux_ = sh.basis == BasisKind::haar ? std::vector<Rgb>{} : subtreeUnshotFlux(sh, sf);
  const ShooterNode root = makeShooterNode(sf, ss.normal, vis_.epsilon(), rectOf(sh.elements[0]), 0, sh.basis,
                                           sh.coeffs(0, Field::unshot), root_pieces_[ss.polygon], shooter_subtree_flux_);
  if (keep) {
    keep->assign(receivers.size(), {});
    for (size_t li = 0; li < receivers.size(); ++li) (*keep)[li].receiver = receivers[li];
  }
  std::atomic<size_t> interactions{0};
  std::vector<double> received(receivers.size(), 0.0);
  forReceiverBlocks(shooter, receivers, blocks, [&](size_t li) {
    const uint32_t r = receivers[li];
    if (kept) {
      depositKept((*kept)[li], sh, solution_.hierarchies[r]);
    } else {
      Interactions counted{0, keep ? &(*keep)[li].links : nullptr};
      // The receiver's region sets how finely this transfer is resolved on it.
      const double eps = solution_.surfaces[r].tolerance * injected_flux;
      refine(root, r, 0, root_pieces_[solution_.surfaces[r].polygon], eps, 0, counted, false);
      interactions.fetch_add(counted.count, std::memory_order_relaxed);
    }
    received[li] = gatheredFlux(solution_.hierarchies[r], polygons_[solution_.surfaces[r].polygon].frame);
    markDirty(r);  // before a later block can put it out: its deposit lives only in memory
  });
  // Summed in link order, so the result does not depend on the thread schedule.
  double total_received = 0.0;
  for (double r : received) total_received += r;
  const double form_factor_sum = shot_flux > 0.0 ? total_received / shot_flux : 0.0;
  if (form_factor_sum > stats.max_raw_form_factor_sum) {
    stats.max_raw_form_factor_sum = form_factor_sum;
    stats.max_form_factor_surface = shooter;
  }
  // Quadrature can overshoot by a hair next to the emitter; never let a shot create light. Nor
  // lose it where none can leave (an enclosed shooter's sum is 1).
  const double deficit = 1.0 - form_factor_sum;
  const bool close = enclosed && form_factor_sum > 0.0 && deficit > 0.0 && deficit < kClosureDeficit;
  const double scale = form_factor_sum > 1.0 || close ? 1.0 / form_factor_sum : 1.0;
  if (close) {
    stats.max_closure_deficit = std::max(stats.max_closure_deficit, deficit);
    ++stats.closed_shots;
  }
  if (scale != 1.0 && keep)
    for (auto& r : *keep)
      for (StoredLink& l : r.links) l.kernel *= scale;
  stats.max_form_factor_sum = std::max(stats.max_form_factor_sum, scale * form_factor_sum);
  refined_interactions_ += interactions.load();
  return scale;
}

ShootingSolver::ReceiverBlocks ShootingSolver::receiverBlocks(const std::vector<uint32_t>& receivers) const {
  ReceiverBlocks blocks;
  for (size_t begin = 0; begin < receivers.size();) {
    const size_t end = pager_.blockEnd(receivers, begin);
    blocks.push_back({begin, end});
    begin = end;
  }
  return blocks;
}

void ShootingSolver::shoot(uint32_t shooter, double injected_flux, SolveStats& stats) {
  const bool keep_all = options_.links == LinkPolicy::all;
  const bool reuse = keep_all && kept_known_[shooter];
  std::vector<uint32_t> receivers;
  bool enclosed = false;
  if (options_.links == LinkPolicy::none) {
    DiscoveredLinks found = discoverLinks(shooter);  // found again at every shot, kept nowhere
    receivers = std::move(found.receivers);
    enclosed = found.enclosed;
  } else {
    receivers = linksOf(shooter);
    enclosed = enclosed_[shooter];
    if (reuse) {
      receivers.clear();
      for (const auto& r : kept_[shooter]) receivers.push_back(r.receiver);
    }
  }
  // The transfer runs in parallel over the receivers: every hierarchy it touches is in memory first.
  pager_.pin(shooter);
  const ReceiverBlocks blocks = receiverBlocks(receivers);
  std::vector<ReceiverLinks> keep;
  const double scale = transfer(shooter, receivers, blocks, enclosed, injected_flux,
                                reuse ? &kept_[shooter] : nullptr, keep_all && !reuse ? &keep : nullptr, stats);
  forReceiverBlocks(shooter, receivers, blocks, [&](size_t li) {
    SurfaceHierarchy& h = solution_.hierarchies[receivers[li]];
    if (scale != 1.0) scaleGathered(h, scale);
    pushPull(h, solution_.surfaces[receivers[li]].reflectance);
    markDirty(receivers[li]);
  });
  clearUnshot(solution_.hierarchies[shooter]);
  markDirty(shooter);
  pager_.release();
  if (reuse) ++stats.reused_shots;
  if (keep_all && !reuse) {
    dropEmpty(keep);
    kept_count_ += linkCount(keep);
    kept_bytes_ += linkBytes(keep);
    kept_[shooter] = std::move(keep);
    kept_known_[shooter] = true;
    stats.stored_links = std::max(stats.stored_links, kept_count_);
    stats.stored_link_bytes = std::max(stats.stored_link_bytes, kept_bytes_);
  }
}

std::vector<ReceiverLinks> ShootingSolver::linksFrom(uint32_t source, double injected_flux, SolveStats& stats) {
  // The oracle weighs a transfer by the radiosity the shooter has not shot: here all it has.
  for (Element& e : solution_.hierarchies[source].elements) e.unshot = e.radiosity;
  const std::vector<uint32_t> receivers = linksOf(source);
  std::vector<ReceiverLinks> links;
  // No closure here: the kernels serve every later radiosity of the source, and a scale fitted
  // to one distribution over-delivers for another (a closed room of ρ 0.9 read 2% high).
  transfer(source, receivers, receiverBlocks(receivers), false, injected_flux, nullptr, &links, stats);
  for (uint32_t r : receivers)
    for (Element& e : solution_.hierarchies[r].elements) e.gathered = Rgb(0.0);
  clearUnshot(solution_.hierarchies[source]);
  dropEmpty(links);
  return links;
}

size_t ShootingSolver::startFromEmission() {
  resetToEmission();
  const size_t pairs = directPass();
  pager_.makeAllResident();  // the gathering solver reads every hierarchy
  return pairs;
}

void ShootingSolver::storeHierarchies() {
  std::fill(dirty_.begin(), dirty_.end(), 1);
  putDirtyHierarchies();
  store_.checkpoint();
}

void ShootingSolver::putDirtyHierarchies() {
  for (uint32_t s = 0; s < solution_.hierarchies.size(); ++s) {
    // A paged-out hierarchy was put when it was evicted.
    if (!dirty_[s] || !pager_.resident(s)) continue;
    putHierarchy(store_, {storage::RecordKind::hierarchy, s}, solution_.hierarchies[s]);
    dirty_[s] = 0;
  }
}

const std::vector<double>& ShootingSolver::unshotOfEverySurface() const {
  if (tallies_.live) return currentTallies().unshot_lm;
  unshot_scratch_.resize(solution_.surfaces.size());
  for (uint32_t s = 0; s < solution_.surfaces.size(); ++s) unshot_scratch_[s] = pager_.unshotLumens(s);
  return unshot_scratch_;
}

void ShootingSolver::startTallies() {
  const size_t n = solution_.surfaces.size();
  tallies_.unshot_lm.resize(n);
  tallies_.elements.resize(n);
  tallies_.element_total = 0;
  for (uint32_t s = 0; s < n; ++s) {
    tallies_.unshot_lm[s] = pager_.unshotLumens(s);
    tallies_.elements[s] = pager_.elementCount(s);
    tallies_.element_total += tallies_.elements[s];
  }
  changed_.assign(n, 0);
  tallies_.live = true;
}

const ShootingSolver::Tallies& ShootingSolver::currentTallies() const {
  for (uint32_t s = 0; s < changed_.size(); ++s) {
    if (!changed_[s]) continue;
    changed_[s] = 0;
    tallies_.unshot_lm[s] = pager_.unshotLumens(s);
    tallies_.element_total -= tallies_.elements[s];
    tallies_.elements[s] = pager_.elementCount(s);
    tallies_.element_total += tallies_.elements[s];
  }
  return tallies_;
}

void ShootingSolver::stopTallies(bool check) {
  if (!tallies_.live) return;
  if (check) {
    const Tallies& t = currentTallies();
    for (uint32_t s = 0; s < t.unshot_lm.size(); ++s)
      if (t.unshot_lm[s] != pager_.unshotLumens(s) || t.elements[s] != pager_.elementCount(s))
        throw std::logic_error("solver: surface " + std::to_string(s) +
                               " changed during the shots without being marked changed");
  }
  tallies_.live = false;
}

int32_t ShootingSolver::selectShooter(double& total_unshot_lm) const {
  const std::vector<double>& unshot = unshotOfEverySurface();
  int32_t best = -1;
  double best_lm = 0.0;
  total_unshot_lm = 0.0;
  for (uint32_t s = 0; s < unshot.size(); ++s) {
    const double u = unshot[s];
    total_unshot_lm += u;
    // Surfaces within rounding of each other (a symmetric room's equal walls) go in index
    // order: a plain > would let the last bits, which move with the emission's scale, pick
    // another shooter and so another mesh.
    if (u > best_lm * (1.0 + kShooterTie)) {
      best_lm = u;
      best = static_cast<int32_t>(s);
    }
  }
  const bool local = pager_.enabled() && options_.locality_window > 0.0;
  return local && best >= 0 ? localShooter(unshot, best_lm) : best;
}

// Teller et al.'s ordering, for a store larger than the cache: among the surfaces with nearly
// the most unshot flux, the one whose shot reads the fewest hierarchies back from the store
// (itself and its receivers, where its links are known); ties to the larger flux, then the
// lower index, so the order does not depend on the thread count.
int32_t ShootingSolver::localShooter(const std::vector<double>& unshot, double best_lm) const {
  const double floor_lm = best_lm * (1.0 - options_.locality_window);
  int32_t chosen = -1;
  size_t chosen_misses = 0;
  double chosen_lm = 0.0;
  for (uint32_t s = 0; s < unshot.size(); ++s) {
    const double u = unshot[s];
    if (!(u > 0.0) || u < floor_lm) continue;
    size_t misses = pager_.resident(s) ? 0 : 1;
    if (links_known_[s])
      for (const uint32_t r : links_[s]) misses += pager_.resident(r) ? 0 : 1;
    if (chosen < 0 || misses < chosen_misses || (misses == chosen_misses && u > chosen_lm * (1.0 + kShooterTie))) {
      chosen = static_cast<int32_t>(s);
      chosen_misses = misses;
      chosen_lm = u;
    }
  }
  return chosen;
}

double ShootingSolver::totalUnshot() const {
  double total = 0.0;
  selectShooter(total);
  return total;
}

size_t elementCount(const Solution& solution) {
  size_t n = 0;
  for (const auto& h : solution.hierarchies) n += h.elements.size();
  return n;
}

void ShootingSolver::resetToEmission() {
  for (uint32_t s = 0; s < solution_.surfaces.size(); ++s) {
    pager_.pin(s);
    rad::resetToEmission(solution_.hierarchies[s], solution_.surfaces[s].exitance);
    // Marked after the change: a surface evicted before its turn came was put as it was.
    markDirty(s);
    pager_.release();  // one at a time: the loop is serial, and a refined hierarchy may be large
  }
}

SolveStats ShootingSolver::solve(const std::function<void(const ConvergencePoint&, size_t)>& progress) {
  SolveStats stats;
  auto t0 = Clock::now();
  bool resumed = false;
  // A solve changes the hierarchies a previous one put out: they page back in as it asks.
  solution_.paged_out.reset();
  output_cache_.reset();
  if (options_.resume) {
    if (const auto state = loadCheckpoint(stats)) {
      // The series goes on from where the killed bake left it.
      t0 -= std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(state->elapsed_s));
      if (state->finished) {
        recordMeshBudget(stats);
        pageOutForOutputs();
        return stats;
      }
      resumed = true;
    }
  }
  last_checkpoint_ = Clock::now();
  for (int pass = resumed ? pass_ : 0; pass < std::max(1, options_.passes); ++pass) {
    pass_ = pass;
    if (!resumed) {
      // Also before the first pass: hierarchies loaded from the store start from the emission.
      resetToEmission();
      // Kept interactions are chosen again on the mesh the last pass refined.
      kept_.assign(solution_.surfaces.size(), {});
      kept_known_.assign(solution_.surfaces.size(), false);
      kept_count_ = kept_bytes_ = 0;
      mesh_before_ = meshElements();
    }
    solvePass(stats, t0, progress, resumed);
    resumed = false;
    ++stats.passes;
    // A pass that refined less than 1% more leaves the mesh as good as settled.
    if (stats.stopped_by_time || meshElements() <= mesh_before_ + mesh_before_ / 100) break;
  }
  stats.top_level_links = total_links_;
  stats.refined_interactions = refined_interactions_;
  recordMeshBudget(stats);
  std::fill(dirty_.begin(), dirty_.end(), 1);
  pageOutForOutputs();
  saveCheckpoint(stats, secondsSince(t0), true);
  return stats;
}

void ShootingSolver::pageOutForOutputs() {
  if (!pager_.enabled()) return;
  // The outputs read the hierarchies through a cache as large as the solve's.
  output_cache_ = pager_.pageOutForReading(pager_.limit());
  solution_.paged_out = output_cache_;
}

void ShootingSolver::solvePass(SolveStats& stats, Clock::time_point t0,
                               const std::function<void(const ConvergencePoint&, size_t)>& progress, bool resumed) {
  stats.converged = false;
  if (!resumed) {
    const auto t_direct = Clock::now();
    stats.direct_light_pairs = directPass();
    stats.direct_s += secondsSince(t_direct);
    injected_ = totalUnshot();
    stats.injected_flux_lm = injected_;
  }
  const auto record = [&](double unshot, bool last) {
    ConvergencePoint p;
    p.t_s = secondsSince(t0);
    p.unshot_fraction = injected_ > 0.0 ? unshot / injected_ : 0.0;
    p.residual = p.unshot_fraction;
    p.elements = meshElements();
    p.rss_bytes = currentRssBytes();
    p.pass = stats.passes + 1;
    // Keep the series short: every shot early on, then a geometric thinning.
    if (last || stats.shots < 64 || (stats.shots & (stats.shots - 1)) == 0 || stats.convergence.empty() ||
        p.t_s - stats.convergence.back().t_s > 0.25)
      stats.convergence.push_back(p);
    if (progress) progress(p, stats.shots);
  };
  const auto t_shoot = Clock::now();
  double unshot_before_shot = injected_;
  if (!options_.interreflection) {
    record(0.0, true);
    stats.converged = true;
    return;
  }
  startTallies();
  // Thrown out of the loop, the tallies stop unchecked: later code need not mark its changes.
  struct StopTallies {
    ShootingSolver& solver;
    ~StopTallies() { solver.stopTallies(false); }
  } const stop_tallies{*this};
  while (true) {
    double unshot = 0.0;
    const int32_t shooter = selectShooter(unshot);
    if (stats.shots > 0)
      stats.max_power_created_lm = std::max(stats.max_power_created_lm, unshot - unshot_before_shot);
    const double fraction = injected_ > 0.0 ? unshot / injected_ : 0.0;
    const bool last = shooter < 0 || fraction <= options_.residual || secondsSince(t0) > options_.time_limit_s;
    record(unshot, last);
    if (!std::isfinite(fraction)) throw std::runtime_error("solver: the unshot power is not finite");
    if (shooter < 0 || fraction <= options_.residual) {
      stats.converged = true;
      break;
    }
    if (secondsSince(t0) > options_.time_limit_s) {
      stats.stopped_by_time = true;
      break;
    }
    unshot_before_shot = unshot;
    freezeMeshOverLimit();
    shoot(static_cast<uint32_t>(shooter), injected_, stats);
    ++stats.shots;
    if (options_.checkpoint_interval_s > 0.0 && secondsSince(last_checkpoint_) >= options_.checkpoint_interval_s) {
      SolveStats so_far = stats;
      so_far.shooting_s += secondsSince(t_shoot);
      saveCheckpoint(so_far, secondsSince(t0), false);
    }
  }
  stopTallies(true);
  stats.shooting_s += secondsSince(t_shoot);
}

namespace {

// The solver's record in the store's meta records (the bake's own records use other ids).
constexpr storage::RecordKey kSolverStateKey{storage::RecordKind::meta, 1};
constexpr int kCheckpointVersion = 1;

nlohmann::json convergenceToJson(const std::vector<ConvergencePoint>& series) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : series)
    out.push_back({c.t_s, c.residual, c.unshot_fraction, c.elements, c.rss_bytes, c.pass});
  return out;
}

std::vector<ConvergencePoint> convergenceFromJson(const nlohmann::json& j) {
  std::vector<ConvergencePoint> series;
  for (const auto& row : j)
    series.push_back({row.at(0).get<double>(), row.at(1).get<double>(), row.at(2).get<double>(),
                      row.at(3).get<size_t>(), row.at(4).get<size_t>(), row.at(5).get<int>()});
  return series;
}

}  // namespace

void ShootingSolver::saveCheckpoint(const SolveStats& stats, double elapsed_s, bool finished) {
  putDirtyHierarchies();
  // Channel-group solves (checkpoints off) share the store's links and hierarchies but keep
  // the luminance solve's state record.
  if (options_.checkpoint_interval_s > 0.0) {
    const nlohmann::json state = {
        {"version", kCheckpointVersion},
        {"surfaces", solution_.surfaces.size()},
        {"finished", finished},
        {"elapsed_s", elapsed_s},
        {"pass", pass_},
        {"mesh_before", mesh_before_},
        {"injected", injected_},
        {"refined_interactions", refined_interactions_},
        {"mesh_frozen", mesh_frozen_},
        {"direct_coarsening", direct_coarsening_},
        {"mesh_frozen_at_elements", mesh_frozen_at_elements_},
        {"stats", {{"shots", stats.shots},
                   {"passes", stats.passes},
                   {"injected_flux_lm", stats.injected_flux_lm},
                   {"direct_s", stats.direct_s},
                   {"direct_light_pairs", stats.direct_light_pairs},
                   {"shooting_s", stats.shooting_s},
                   {"converged", stats.converged},
                   {"stopped_by_time", stats.stopped_by_time},
                   {"max_form_factor_sum", stats.max_form_factor_sum},
                   {"max_raw_form_factor_sum", stats.max_raw_form_factor_sum},
                   {"max_closure_deficit", stats.max_closure_deficit},
                   {"closed_shots", stats.closed_shots},
                   {"max_form_factor_surface", stats.max_form_factor_surface},
                   {"max_power_created_lm", stats.max_power_created_lm},
                   {"top_level_links", stats.top_level_links},
                   {"refined_interactions", stats.refined_interactions},
                   {"convergence", convergenceToJson(stats.convergence)}}}};
    const std::string text = state.dump();
    store_.put(kSolverStateKey, toBytes(text.data(), text.size()));
  }
  store_.checkpoint();
  last_checkpoint_ = Clock::now();
}

bool ShootingSolver::hasCheckpoint() const { return store_.contains(kSolverStateKey); }

std::optional<ShootingSolver::Resumed> ShootingSolver::loadCheckpoint(SolveStats& stats) {
  const auto bytes = store_.get(kSolverStateKey);
  if (!bytes) return std::nullopt;
  const std::string text(reinterpret_cast<const char*>(bytes->data()), bytes->size());
  const nlohmann::json state = nlohmann::json::parse(text, nullptr, false);
  if (state.is_discarded() || state.value("version", 0) != kCheckpointVersion)
    throw std::runtime_error("checkpoint: the solver state record is unreadable or of another version");
  if (state.value("surfaces", size_t{0}) != solution_.surfaces.size())
    throw std::runtime_error("checkpoint: it has " + std::to_string(state.value("surfaces", size_t{0})) +
                             " surfaces, the scene " + std::to_string(solution_.surfaces.size()) +
                             ": not a checkpoint of this scene");
  try {
    loadHierarchies();
    pass_ = state.at("pass").get<int>();
    mesh_before_ = state.at("mesh_before").get<size_t>();
    injected_ = state.at("injected").get<double>();
    refined_interactions_ = state.at("refined_interactions").get<size_t>();
    mesh_frozen_ = state.value("mesh_frozen", false);
    direct_coarsening_ = state.value("direct_coarsening", 1.0);
    mesh_frozen_at_elements_ = state.value("mesh_frozen_at_elements", size_t{0});
    const auto& j = state.at("stats");
    stats.shots = j.at("shots").get<size_t>();
    stats.passes = j.at("passes").get<int>();
    stats.injected_flux_lm = j.at("injected_flux_lm").get<double>();
    stats.direct_s = j.at("direct_s").get<double>();
    stats.direct_light_pairs = j.at("direct_light_pairs").get<size_t>();
    stats.shooting_s = j.at("shooting_s").get<double>();
    stats.converged = j.at("converged").get<bool>();
    stats.stopped_by_time = j.at("stopped_by_time").get<bool>();
    stats.max_form_factor_sum = j.at("max_form_factor_sum").get<double>();
    stats.max_raw_form_factor_sum = j.at("max_raw_form_factor_sum").get<double>();
    stats.max_closure_deficit = j.value("max_closure_deficit", 0.0);
    stats.closed_shots = j.value("closed_shots", size_t{0});
    stats.max_form_factor_surface = j.at("max_form_factor_surface").get<uint32_t>();
    stats.max_power_created_lm = j.at("max_power_created_lm").get<double>();
    stats.top_level_links = j.at("top_level_links").get<size_t>();
    stats.refined_interactions = j.at("refined_interactions").get<size_t>();
    stats.convergence = convergenceFromJson(j.at("convergence"));
    std::fill(dirty_.begin(), dirty_.end(), 0);
    // The link lists found before the kill count as found (and are not searched again).
    for (uint32_t s = 0; s < solution_.surfaces.size(); ++s)
      if (store_.contains({storage::RecordKind::links, s})) linksOf(s);
    return Resumed{state.at("elapsed_s").get<double>(), state.at("finished").get<bool>()};
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("checkpoint: the solver state record is damaged: ") + e.what());
  }
}

void accumulateStats(SolveStats& total, const SolveStats& part, double t_offset, int pass_offset) {
  total.shots += part.shots;
  total.passes += part.passes;
  total.top_level_links = std::max(total.top_level_links, part.top_level_links);
  total.stored_links = std::max(total.stored_links, part.stored_links);
  total.stored_link_bytes = std::max(total.stored_link_bytes, part.stored_link_bytes);
  total.reused_shots += part.reused_shots;
  total.iterations += part.iterations;
  total.refined_interactions += part.refined_interactions;
  total.direct_s += part.direct_s;
  total.shooting_s += part.shooting_s;
  total.converged = total.converged && part.converged;
  total.stopped_by_time = total.stopped_by_time || part.stopped_by_time;
  total.max_form_factor_sum = std::max(total.max_form_factor_sum, part.max_form_factor_sum);
  total.max_raw_form_factor_sum = std::max(total.max_raw_form_factor_sum, part.max_raw_form_factor_sum);
  total.max_closure_deficit = std::max(total.max_closure_deficit, part.max_closure_deficit);
  total.closed_shots += part.closed_shots;
  total.max_power_created_lm = std::max(total.max_power_created_lm, part.max_power_created_lm);
  for (ConvergencePoint c : part.convergence) {
    c.t_s += t_offset;
    c.pass += pass_offset;
    total.convergence.push_back(c);
  }
}

}  // namespace rad
