#include "engine/solver/gathering_solver.h"

#include "engine/core/memory.h"
#include "engine/core/types.h"
#include "engine/mesh/basis.h"
#include "engine/mesh/hierarchy.h"
#include "engine/mesh/surfaces_at.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rad {
namespace {

using Clock = std::chrono::steady_clock;

// A sweep count no converging solve reaches (ρ = 0.99 needs about 900 for a residual of 1e-4).
constexpr int kMaxSweeps = 10000;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double leafArea(const Frame& f, const Element& e) { return elementArea(f, e) * e.coverage; }

double totalFlux(const Solution& solution, const std::vector<Polygon>& polygons) {
  double flux = 0.0;
  for (uint32_t s = 0; s < solution.surfaces.size(); ++s)
    flux += luminance(unshotFlux(solution.hierarchies[s], polygons[solution.surfaces[s].polygon].frame));
  return flux;
}

// A surface that neither emits nor reflects has no radiosity to give: no links leave it.
bool canGiveLight(const Surface& s) { return luminance(s.exitance) > 0.0 || luminance(s.reflectance) > 0.0; }

}  // namespace

GatheringSolver::GatheringSolver(const Scene& scene, const std::vector<Polygon>& polygons,
                                 const Visibility& visibility, storage::ElementStore& store, const BakeOptions& options)
    : Solver(scene, polygons, visibility, store, options),
      links_(mesh_), refiner_(mesh_), direct_pass_(mesh_), checkpoint_(mesh_) {
  refiner_.setClosure(false);
  if (options.basis != BasisKind::haar)
    throw InputError(std::string("the gathering solver has the haar basis only, not ") + basisName(options.basis));
  const Solution& solution = mesh_.solution;
  for (uint32_t s = 0; s < solution.surfaces.size(); ++s)
    if (solution.surfaces[s].basis != BasisKind::haar)
      throw InputError("the gathering solver has the haar basis only: polygon " +
                       std::to_string(solution.surfaces[s].polygon) + " asks for " +
                       basisName(solution.surfaces[s].basis));
}

size_t GatheringSolver::startFromEmission() {
  mesh_.resetToEmission();
  const size_t pairs = direct_pass_.run();
  mesh_.pager.makeAllResident();  // the gathering solver reads every hierarchy
  return pairs;
}

std::vector<ReceiverLinks> GatheringSolver::linksFrom(uint32_t source, double injected_flux, SolveStats& stats) {
  // The oracle weighs a transfer by the radiosity the shooter has not shot: here all it has.
  SurfaceHierarchy& h = mesh_.solution.hierarchies[source];
  for (Element& e : h.elements) e.unshot = e.radiosity;
  const Frame& frame = mesh_.polygons[mesh_.solution.surfaces[source].polygon].frame;
  const int rays = linkRays(mesh_.options, luminance(unshotFlux(h, frame)), injected_flux);
  const std::vector<uint32_t> receivers = links_.of(source, rays);
  std::vector<ReceiverLinks> links;
  // No closure here (setClosure(false) in the constructor): the kernels serve every later
  // radiosity of the source, and a scale fitted to one distribution over-delivers for another (a
  // closed room of ρ 0.9 read 2% high). Its deficit is still recorded.
  refiner_.transfer(source, receivers, mesh_.receiverBlocks(receivers), links_.enclosed(source), injected_flux,
                    nullptr, &links, stats);
  for (uint32_t r : receivers)
    for (Element& e : mesh_.solution.hierarchies[r].elements) e.gathered = Rgb(0.0);
  clearUnshot(mesh_.solution.hierarchies[source]);
  dropEmpty(links);
  return links;
}

void GatheringSolver::keepDirectIrradiance() {
  const Solution& solution = mesh_.solution;
  direct_.assign(solution.surfaces.size(), {});
  for (uint32_t s = 0; s < solution.surfaces.size(); ++s)
    for (const Element& e : solution.hierarchies[s].elements) direct_[s].push_back(e.irradiance);
}

// Elements split since `sizes_before` take their parent's direct irradiance: the direct pass
// found the parent's average good enough, so its pieces share it. Children always come after
// their parent, so one pass in index order reaches every new generation.
void GatheringSolver::inheritDirect(const std::vector<size_t>& sizes_before) {
  const Solution& solution = mesh_.solution;
  for (uint32_t s = 0; s < solution.surfaces.size(); ++s) {
    const auto& elements = solution.hierarchies[s].elements;
    auto& direct = direct_[s];
    direct.resize(elements.size(), Rgb(0.0));
    for (size_t i = 0; i < elements.size(); ++i) {
      const Element& e = elements[i];
      if (e.isLeaf() || static_cast<size_t>(e.first_child) < sizes_before[s]) continue;
      for (int32_t c = 0; c < e.child_count; ++c) direct[e.first_child + c] = direct[i];
    }
  }
}

size_t GatheringSolver::buildLinks(double injected_flux, SolveStats& stats) {
  const Solution& solution = mesh_.solution;
  gather_links_.assign(solution.surfaces.size(), {});
  size_t count = 0;
  for (uint32_t source = 0; source < solution.surfaces.size(); ++source) {
    if (!canGiveLight(solution.surfaces[source])) continue;
    for (const ReceiverLinks& r : linksFrom(source, injected_flux, stats)) {
      for (const StoredLink& l : r.links)
        gather_links_[r.receiver].push_back({l.receiver_element, source, l.source_element, static_cast<float>(l.kernel)});
      count += r.links.size();
    }
    if (count > mesh_.options.max_links)
      throw InputError("the gathering solver's links pass max_links (" + std::to_string(mesh_.options.max_links) +
                       ") after " + std::to_string(source + 1) + " of " + std::to_string(solution.surfaces.size()) +
                       " surfaces: use --solver shooting for a scene this size, or raise max_links");
  }
  for (auto& l : gather_links_) l.shrink_to_fit();
  return count;
}

// Gathers into one receiver over its links, from the radiosity every source has now (the
// sources gathered earlier in this sweep included: Gauss–Seidel), and pushes and pulls it.
// Returns the flux its radiosity changed by (lm).
double GatheringSolver::gatherInto(uint32_t receiver) {
  Solution& solution = mesh_.solution;
  SurfaceHierarchy& h = solution.hierarchies[receiver];
  const Surface& s = solution.surfaces[receiver];
  for (const GatherLink& l : gather_links_[receiver])
    h.elements[l.receiver_element].gathered +=
        static_cast<double>(l.kernel) * solution.hierarchies[l.source_surface].elements[l.source_element].radiosity;
  previous_.assign(h.elements.size(), 0.0);
  for (size_t i = 0; i < h.elements.size(); ++i) {
    Element& e = h.elements[i];
    if (!e.isLeaf()) continue;
    previous_[i] = luminance(e.radiosity);
    e.irradiance = direct_[receiver][i];
    e.radiosity = s.exitance + s.reflectance * direct_[receiver][i];
  }
  pushPull(h, s.reflectance);
  const Frame& f = mesh_.polygons[s.polygon].frame;
  double change = 0.0;
  for (size_t i = 0; i < h.elements.size(); ++i)
    if (h.elements[i].isLeaf()) change += leafArea(f, h.elements[i]) * std::abs(luminance(h.elements[i].radiosity) - previous_[i]);
  return change;
}

double GatheringSolver::sweep() {
  double change = 0.0;
  for (uint32_t r = 0; r < gather_links_.size(); ++r) change += gatherInto(r);
  return change;
}

SolveStats GatheringSolver::solve(const Progress& progress) {
  SolveStats stats;
  const auto t0 = Clock::now();
  Solution& solution = mesh_.solution;
  stats.direct_light_pairs = startFromEmission();
  stats.direct_s = secondsSince(t0);
  keepDirectIrradiance();
  // Emission plus the first reflection of direct light, as the shooting solver counts it.
  const double injected = totalFlux(solution, mesh_.polygons);
  for (auto& h : solution.hierarchies) clearUnshot(h);
  stats.injected_flux_lm = injected;
  const double stop = residualOf(mesh_.options) * injected;
  const auto t_solve = Clock::now();
  const auto record = [&](double change, bool last) {
    ConvergencePoint p;
    p.t_s = secondsSince(t0);
    p.residual = p.unshot_fraction = injected > 0.0 ? change / injected : 0.0;
    p.elements = elementCount(solution);
    p.rss_bytes = currentRssBytes();
    p.pass = stats.passes + 1;
    if (last || stats.iterations < 64 || (stats.iterations & (stats.iterations - 1)) == 0) stats.convergence.push_back(p);
    if (progress) progress(p, static_cast<size_t>(stats.iterations));
  };
  for (int round = 0; round < std::max(1, mesh_.options.passes); ++round) {
    std::vector<size_t> sizes;
    for (const auto& h : solution.hierarchies) sizes.push_back(h.elements.size());
    const size_t before = elementCount(solution);
    const size_t links = buildLinks(injected, stats);
    stats.stored_links = std::max(stats.stored_links, links);
    stats.stored_link_bytes = std::max(stats.stored_link_bytes, links * sizeof(GatherLink) +
                                                                     gather_links_.size() * sizeof(gather_links_[0]));
    inheritDirect(sizes);
    stats.converged = false;
    double change = injected;
    for (int k = 0; k < kMaxSweeps; ++k) {
      change = sweep();
      ++stats.iterations;
      if (!std::isfinite(change)) throw std::runtime_error("gathering solver: the radiosity is not finite");
      const bool done = change <= stop;
      const bool out_of_time = secondsSince(t0) > mesh_.options.time_limit_s;
      record(change, done || out_of_time);
      if (done) {
        stats.converged = true;
        break;
      }
      if (out_of_time) {
        stats.stopped_by_time = true;
        break;
      }
    }
    ++stats.passes;
    if (stats.stopped_by_time || elementCount(solution) <= before + before / 100) break;
  }
  // Nothing is left unshot: every element holds its solved radiosity.
  for (auto& h : solution.hierarchies) clearUnshot(h);
  stats.shooting_s = secondsSince(t_solve);
  stats.top_level_links = links_.total();
  stats.refined_interactions = refiner_.refinedInteractions();
  checkpoint_.storeHierarchies();
  return stats;
}

}  // namespace rad
