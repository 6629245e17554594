#include "engine/solver/refinement.h"

#include "engine/kernel/emitter_samples.h"
#include "engine/kernel/form_factor.h"
#include "engine/kernel/gauss_legendre.h"
#include "engine/solver/element_quadrature.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>

namespace rad {
namespace {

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
// A partly hidden deposit is re-traced through the penumbra grid only when its visibility error
// bound exceeds this share of the oracle's tolerance: most partly hidden deposits of a furnished
// room lie far below it, and re-tracing them was most of the solve's rays for no visible gain.
constexpr double kPenumbraRetraceShare = 1e-2;
// The largest form-factor deficit of an enclosed shooter taken for quadrature error and
// restored. An opening that takes a share p of the shooter's light escapes all 2048 discovery
// rays with probability (1 − p)^2048: 13% at p = 1e-3, 2e-9 at p = 1e-2. A deficit this large
// with no ray escaping is the quadrature's; the worst an unseen opening costs is about 0.1%.
constexpr double kClosureDeficit = 1e-2;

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

// Each sample's unshot radiosity over the node's mean, where the node spans leaves (else none:
// below a leaf the Haar shooter is uniform, and a higher-order one has its cells).
std::vector<double> sampleBrightness(const ShooterNode& shooter, const SurfaceHierarchy& sh, const Frame& sf,
                                     const std::vector<Vec3>& samples) {
  const double mean = luminance(shooter.unshot);
  if (shooter.element < 0 || sh.elements[shooter.element].isLeaf() || !(mean > 0.0)) return {};
  std::vector<double> brightness;
  brightness.reserve(samples.size());
  for (const Vec3& y : samples) {
    const Vec2 st = sf.local(y);
    brightness.push_back(luminance(sh.leafAt(st.x, st.y).unshot) / mean);
  }
  return brightness;
}

// The transfer is about to be deposited while the shooter is partly or wholly hidden: its four
// shadow-ray samples give the visible share in quarters only, which is the penumbra's error once
// the elements are small. The deposit's visibility is taken again from a finer grid on the
// shooter, each sample weighted by the unshot light there: the samples a finer grid adds can see
// a part of the shooter the light has not reached (the dark room's half of a shared ceiling).
void seePenumbraFinely(const Visibility& vis, const ShooterNode& shooter, const SurfaceHierarchy& sh, const Frame& sf,
                       const Vec3& shooter_normal, BasisKind receiver_basis, const Vec3& receiver_normal,
                       const std::vector<QuadPoint>& points, const std::vector<double>& unoccluded_g,
                       const std::vector<Rgb>& unoccluded_e, std::vector<double>& g, std::vector<Rgb>& e, double& mean,
                       BasisValues& projected, int order) {
  const std::vector<Vec3> samples =
      penumbraSamples(sf, shooter.rect, shooter.pieces, shooter_normal, vis.epsilon(), kPenumbraSamplesPerAxis);
  const std::vector<double> brightness = sampleBrightness(shooter, sh, sf, samples);
  for (size_t q = 0; q < points.size(); ++q) {
    if (!points[q].inside || !(unoccluded_g[q] > 0.0)) continue;
    const double v = kernelWeightedVisibleFraction(vis, points[q].x + vis.epsilon() * receiver_normal, receiver_normal,
                                                   samples, shooter_normal, brightness);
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


void depositKept(const ReceiverLinks& kept, const SurfaceHierarchy& source, SurfaceHierarchy& receiver) {
  for (const StoredLink& l : kept.links)
    receiver.elements[l.receiver_element].gathered += source.elements[l.source_element].unshot * l.kernel;
}

// The kernel at the receiver's Gauss points. g: the received irradiance per unit of the
// shooter's mean unshot luminance (b); e: the received irradiance itself where a varying shooter
// (its sub-cells, `cells`) makes it more than unshot × g; unoccluded: g without the shadow rays.
struct KernelSamples {
  std::vector<double> g, unoccluded_g;
  std::vector<Rgb> e, unoccluded_e;
  bool any_visible = false, any_blocked = false;
  double mean = 0.0, unoccluded_mean = 0.0;
};

KernelSamples sampleKernel(const Visibility& vis, const ShooterNode& shooter, const Vec3& shooter_normal,
                           const Vec3& receiver_normal, const std::vector<QuadPoint>& points, bool cells, double b,
                           bool unoccluded) {
  KernelSamples k;
  std::vector<double>& g = k.g;
  std::vector<double>& unoccluded_g = k.unoccluded_g;
  std::vector<Rgb>& e = k.e;
  std::vector<Rgb>& unoccluded_e = k.unoccluded_e;
  g.assign(points.size(), 0.0);
  unoccluded_g.assign(points.size(), 0.0);
  e.assign(cells ? points.size() : 0, Rgb(0.0));
  unoccluded_e = e;
  for (size_t q = 0; q < points.size(); ++q) {
    if (!points[q].inside) continue;
    double f = 0.0;
    Rgb received(0.0);
    if (!cells) {
      f = formFactorToPieces(points[q].x, receiver_normal, shooter.world, shooter_normal);
    } else {
      for (const ShooterCell& cell : shooter.cells) {
        const double fc = formFactorToPieces(points[q].x, receiver_normal, cell.world, shooter_normal);
        received += fc * cell.value;
        f += fc * luminance(cell.value) / b;
      }
    }
    double v = 1.0;
    if (f > 0.0 && !unoccluded) {
      v = visibleFraction(vis, points[q].x + vis.epsilon() * receiver_normal, receiver_normal, shooter.samples);
      if (v > 0.0) k.any_visible = true;
      if (v < 1.0) k.any_blocked = true;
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
  for (size_t q = 0; q < points.size(); ++q) {
    k.mean += points[q].w * g[q];
    k.unoccluded_mean += points[q].w * unoccluded_g[q];
  }
  return k;
}

}  // namespace

// What refine() counts, and where it keeps the interactions it deposits (nullptr: nowhere).
struct Refiner::Interactions {
  size_t count = 0;
  std::vector<StoredLink>* kept = nullptr;
};

double Refiner::transfer(uint32_t shooter, const std::vector<uint32_t>& receivers,
                                const SolverMesh::ReceiverBlocks& blocks, bool enclosed, double injected_flux,
                                const std::vector<ReceiverLinks>* kept, std::vector<ReceiverLinks>* keep,
                                SolveStats& stats) {
  shooter_surface_ = shooter;
  const Surface& ss = mesh_.solution.surfaces[shooter];
  const Frame& sf = mesh_.polygons[ss.polygon].frame;
  const SurfaceHierarchy& sh = mesh_.solution.hierarchies[shooter];
  const double shot_flux = luminance(unshotFlux(sh, sf));
  shooter_subtree_flux_ = sh.basis == BasisKind::haar ? std::vector<Rgb>{} : subtreeUnshotFlux(sh, sf);
  const ShooterNode root = makeShooterNode(sf, ss.normal, mesh_.vis.epsilon(), rectOf(sh.elements[0]), 0, sh.basis,
                                           sh.coeffs(0, Field::unshot), mesh_.root_pieces[ss.polygon], shooter_subtree_flux_);
  if (keep) {
    keep->assign(receivers.size(), {});
    for (size_t li = 0; li < receivers.size(); ++li) (*keep)[li].receiver = receivers[li];
  }
  std::atomic<size_t> interactions{0};
  std::vector<double> received(receivers.size(), 0.0);
  mesh_.forReceiverBlocks(shooter, receivers, blocks, [&](size_t li) {
    const uint32_t r = receivers[li];
    if (kept) {
      depositKept((*kept)[li], sh, mesh_.solution.hierarchies[r]);
    } else {
      Interactions counted{0, keep ? &(*keep)[li].links : nullptr};
      // The receiver's region sets how finely this transfer is resolved on it.
      const double eps = mesh_.solution.surfaces[r].tolerance * injected_flux;
      refine(root, r, 0, mesh_.root_pieces[mesh_.solution.surfaces[r].polygon], eps, 0, counted, false);
      interactions.fetch_add(counted.count, std::memory_order_relaxed);
    }
    received[li] = gatheredFlux(mesh_.solution.hierarchies[r], mesh_.polygons[mesh_.solution.surfaces[r].polygon].frame);
    mesh_.markDirty(r);  // before a later block can put it out: its deposit lives only in memory
  });
  // Summed in link order, so the result does not depend on the thread schedule.
  double total_received = 0.0;
  for (double r : received) total_received += r;
  const double form_factor_sum = shot_flux > 0.0 ? total_received / shot_flux : 0.0;
  if (form_factor_sum > stats.max_raw_form_factor_sum) {
    stats.max_raw_form_factor_sum = form_factor_sum;
    stats.max_form_factor_surface = shooter;
  }
  if (shot_flux > 0.0 && stats.shot_sums.size() < SolveStats::kMaxShotSums)
    stats.shot_sums.push_back({shooter, form_factor_sum, enclosed});
  // Quadrature can overshoot by a hair next to the emitter; never let a shot create light. Nor
  // lose it where none can leave (an enclosed shooter's sum is 1).
  const double deficit = 1.0 - form_factor_sum;
  if (enclosed && shot_flux > 0.0) {
    stats.max_closure_deficit = std::max(stats.max_closure_deficit, deficit);
    ++stats.enclosed_shots;
  }
  const bool close = restore_closure_ && enclosed && form_factor_sum > 0.0 && deficit > 0.0 && deficit < kClosureDeficit;
  const double scale = form_factor_sum > 1.0 || close ? 1.0 / form_factor_sum : 1.0;
  if (enclosed && shot_flux > 0.0) {
    stats.enclosed_shot_lm += shot_flux;
    stats.enclosed_lost_lm += shot_flux * std::max(0.0, 1.0 - scale * form_factor_sum);
  }
  if (close) ++stats.closed_shots;
  if (scale != 1.0 && keep)
    for (auto& r : *keep)
      for (StoredLink& l : r.links) l.kernel *= scale;
  stats.max_form_factor_sum = std::max(stats.max_form_factor_sum, scale * form_factor_sum);
  refined_interactions_ += interactions.load();
  return scale;
}

void Refiner::refine(const ShooterNode& shooter, uint32_t receiver, int32_t element,
                            const Pieces& pieces, double eps, int depth, Interactions& interactions,
                            bool unoccluded) {
  ++interactions.count;
  const Surface& rs = mesh_.solution.surfaces[receiver];
  const Frame& rf = mesh_.polygons[rs.polygon].frame;
  SurfaceHierarchy& rh = mesh_.solution.hierarchies[receiver];
  const Surface& ss = mesh_.solution.surfaces[shooter_surface_];
  const Frame& sf = mesh_.polygons[ss.polygon].frame;
  const SurfaceHierarchy& sh = mesh_.solution.hierarchies[shooter_surface_];

  const FrameRect rect = rectOf(rh.elements[element]);
  // Next to the shooter the kernel is near-singular: a higher-order rule keeps the
  // quadrature from overshooting the closed form there.
  const bool near_field = glm::length(rf.point(0.5 * (rect.s0 + rect.s1), 0.5 * (rect.t0 + rect.t1)) -
                                      sf.point(0.5 * (shooter.rect.s0 + shooter.rect.s1),
                                               0.5 * (shooter.rect.t0 + shooter.rect.t1))) <
                          0.5 * (rectDiameter(rf, rect) + rectDiameter(sf, shooter.rect));
  const int basic_order = basisQuadratureOrder(rs.basis, mesh_.options.receiver_quadrature);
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
  KernelSamples k = sampleKernel(mesh_.vis, shooter, ss.normal, rs.normal, points, cells, b, unoccluded);
  std::vector<double>& g = k.g;
  const std::vector<double>& unoccluded_g = k.unoccluded_g;
  std::vector<Rgb>& e = k.e;
  const std::vector<Rgb>& unoccluded_e = k.unoccluded_e;
  const bool any_visible = k.any_visible, any_blocked = k.any_blocked;
  double mean = k.mean;
  const double unoccluded_mean = k.unoccluded_mean;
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
  // Partial visibility, or every ray blocked: the shooter's parts' own rays may see round the
  // blocker (a penumbra that the parent's few samples call umbra). Whatever the two sizes: a
  // ceiling's four root samples each just above a luminaire hide the whole floor from it.
  const bool hidden = !any_visible && any_blocked;
  const double error_visibility = any_visible && any_blocked ? b * area * mean
                                  : hidden                   ? b * area * unoccluded_mean
                                                             : 0.0;
  const double error_source = area * mean * unshotSpread(shooter, sh);

  const bool receiver_splittable = (mesh_.meshGrows() || !rh.elements[element].isLeaf()) &&
                                   rh.elements[element].coverage > 0.0 &&
                                   rectMaxEdge(rf, rect) > mesh_.min_size && depth < kMaxDepth;
  const bool shooter_splittable = rectMaxEdge(sf, shooter.rect) > mesh_.min_size && depth < kMaxDepth;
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
    for (const ShooterNode& child : shooterChildren(shooter, sh, sf, ss.normal, mesh_.vis.epsilon(), mesh_.options.strip_aspect, shooter_subtree_flux_))
      refine(child, receiver, element, pieces, eps, depth + 1, interactions, clear);
  };
  auto refineReceiver = [&] {
    const std::vector<Pieces> children = rh.elements[element].isLeaf()
                                             ? splitElement(rh, element, rf, pieces, mesh_.options.strip_aspect)
                                             : childPieces(rh, element, pieces);
    const int32_t first = rh.elements[element].first_child;
    for (size_t c = 0; c < children.size(); ++c)
      refine(shooter, receiver, first + static_cast<int32_t>(c), children[c], eps, depth + 1, interactions, clear);
  };

  if (error_source > eps && shooter.element >= 0 && !sh.elements[shooter.element].isLeaf())
    return refineShooter();
  if (std::max(error_receiver, error_visibility) > eps) {
    if (error_visibility > error_receiver && (shooter_larger || hidden) && shooter_splittable) return refineShooter();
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
  // samples are kept: the re-trace is then most of the solve's rays for no visible gain. A
  // receiver the four call wholly hidden from a larger shooter is re-traced too: hundreds of
  // chair seats under a classroom's ceiling, each under the tolerance, were all taken for dark.
  // Not from a smaller or equal one (refined above when it matters): there the finer samples
  // saw past a wall the parts of a shooter's leaf that straddle it.
  if (any_blocked && (any_visible || shooter_larger) && error_visibility > kPenumbraRetraceShare * eps)
    seePenumbraFinely(mesh_.vis, shooter, sh, sf, ss.normal, rs.basis, rs.normal, points, unoccluded_g, unoccluded_e, g, e, mean,
                      projected, order);
  deposit(rh, element, order, shooter.unshot, projected, e);
  // --links all keeps the Haar kernel (the constructor refuses it with other bases).
  if (interactions.kept && mean > 0.0) interactions.kept->push_back({element, shooter.source, mean});
}

void Refiner::deposit(SurfaceHierarchy& h, int32_t element, int order, const Rgb& unshot,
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

}  // namespace rad
