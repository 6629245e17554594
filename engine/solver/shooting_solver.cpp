#include "engine/solver/shooting_solver.h"

#include "engine/core/memory.h"
#include "engine/mesh/hierarchy.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace rad {
namespace {

using Clock = std::chrono::steady_clock;

// A pass that is to be repeated only finds the mesh: the next pass starts again from the
// emission. The mesh grows little once most light is shot (the classroom's: 7,760 elements at
// 9.5% unshot, 7,764 at 5.5%), so such a pass stops at this unshot fraction, and the next one
// refines what is left (and runs again itself if that grew the mesh by more than 1%).
constexpr double kMeshPassResidual = 0.1;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

ShootingSolver::ShootingSolver(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& visibility,
                               storage::ElementStore& store, const BakeOptions& options)
    : Solver(scene, polygons, visibility, store, options),
      links_(mesh_), kept_(mesh_), refiner_(mesh_), direct_(mesh_), queue_(mesh_, links_), checkpoint_(mesh_),
      unshot_light_(mesh_), tail_(mesh_) {}

SolveStats ShootingSolver::solve(const Progress& progress) {
  SolveStats stats;
  auto t0 = Clock::now();
  bool resumed = false;
  // A solve changes the hierarchies a previous one put out: they page back in as it asks.
  mesh_.solution.paged_out.reset();
  mesh_.output_cache.reset();
  if (mesh_.options.resume) {
    if (const auto state = loadCheckpoint(stats)) {
      // The series goes on from where the killed bake left it.
      t0 -= std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(state->elapsed_s));
      if (state->finished) {
        mesh_.recordMeshBudget(stats);
        mesh_.pageOutForOutputs();
        return stats;
      }
      resumed = true;
    }
  }
  checkpoint_.restartClock();
  for (int pass = resumed ? loop_.pass : 0; pass < std::max(1, mesh_.options.passes); ++pass) {
    loop_.pass = pass;
    if (!resumed) {
      // Also before the first pass: hierarchies loaded from the store start from the emission.
      mesh_.resetToEmission();
      // Kept interactions are chosen again on the mesh the last pass refined.
      kept_.clear();
      if (seed_) {
        kept_.adopt(std::move(*seed_));
        seed_.reset();
      }
      loop_.mesh_before = mesh_.meshElements();
    }
    solvePass(stats, t0, progress, resumed);
    resumed = false;
    ++stats.passes;
    // A pass that refined less than 1% more leaves the mesh as good as settled.
    if (stats.stopped_by_time || !loop_.grewThisPass(mesh_.meshElements())) break;
  }
  stats.top_level_links = links_.total();
  stats.refined_interactions = refiner_.refinedInteractions();
  // After an extrapolated tail only the light too small to sweep is unshot: the ambient term
  // would spread it as the sweeps' whole series.
  if (mesh_.options.interreflection) unshot_light_.apply(stats, !stats.tail_extrapolated);
  mesh_.recordMeshBudget(stats);
  std::fill(mesh_.dirty.begin(), mesh_.dirty.end(), 1);
  mesh_.pageOutForOutputs();
  saveCheckpoint(stats, secondsSince(t0), true);
  return stats;
}

void ShootingSolver::solvePass(SolveStats& stats, Clock::time_point t0,
                               const Progress& progress, bool resumed) {
  stats.converged = false;
  if (!resumed) {
    const auto t_direct = Clock::now();
    stats.direct_light_pairs = direct_.run();
    if (mesh_.options.interreflection) unshot_light_.recordDirectPass();
    stats.direct_s += secondsSince(t_direct);
    loop_.injected = queue_.totalUnshot();
    stats.injected_flux_lm = loop_.injected;
  }
  const auto record = [&](double unshot, bool last) {
    ConvergencePoint p;
    p.t_s = secondsSince(t0);
    p.unshot_fraction = loop_.injected > 0.0 ? unshot / loop_.injected : 0.0;
    p.residual = p.unshot_fraction;
    p.elements = mesh_.meshElements();
    p.rss_bytes = currentRssBytes();
    p.pass = stats.passes + 1;
    // Keep the series short: every shot early on, then a geometric thinning.
    if (last || stats.shots < 64 || (stats.shots & (stats.shots - 1)) == 0 || stats.convergence.empty() ||
        p.t_s - stats.convergence.back().t_s > 0.25)
      stats.convergence.push_back(p);
    if (progress) progress(p, stats.shots);
  };
  const auto t_shoot = Clock::now();
  double unshot_before_shot = loop_.injected;
  if (!mesh_.options.interreflection) {
    record(0.0, true);
    stats.converged = true;
    return;
  }
  mesh_.tallies.start(mesh_.solution.surfaces.size());
  tail_.start(queue_.totalUnshot());
  // Thrown out of the loop, the tallies stop unchecked: later code need not mark its changes.
  struct StopTallies {
    SurfaceTallies& tallies;
    ~StopTallies() { tallies.stop(false); }
  } const stop_tallies{mesh_.tallies};
  while (true) {
    double unshot = 0.0;
    const int32_t shooter = queue_.select(unshot);
    if (stats.shots > 0)
      stats.max_power_created_lm = std::max(stats.max_power_created_lm, unshot - unshot_before_shot);
    const double fraction = loop_.injected > 0.0 ? unshot / loop_.injected : 0.0;
    if (!std::isfinite(fraction)) throw std::runtime_error("solver: the unshot power is not finite");
    const bool repeated = loop_.pass + 1 < mesh_.options.passes && loop_.grewThisPass(mesh_.meshElements());
    const double target = repeated ? std::max(residualOf(mesh_.options), kMeshPassResidual) : residualOf(mesh_.options);
    const int32_t next = fraction <= target && !tail_.inLastSweep() ? -1 : tail_.choose(shooter, unshot);
    const bool reached = next < 0;
    // The series point reads what the tail left: its last sweep's unshot light was cleared.
    if (reached && tail_.extrapolated()) unshot = queue_.totalUnshot();
    // The tail's last sweep is not cut short: half of it scaled would count half the series.
    const bool out_of_time = secondsSince(t0) > mesh_.options.time_limit_s && !tail_.inLastSweep();
    const bool last = reached || out_of_time;
    record(unshot, last);
    if (reached) {
      stats.converged = true;
      break;
    }
    if (out_of_time) {
      stats.stopped_by_time = true;
      break;
    }
    unshot_before_shot = unshot;
    mesh_.freezeMeshOverLimit();
    const double shot_lm = mesh_.tallies.unshotLumens()[static_cast<uint32_t>(next)];
    shoot(static_cast<uint32_t>(next), loop_.injected, stats);
    tail_.shot(shot_lm);
    ++stats.shots;
    // Not within the tail's last sweep: resumed from there, its scaled deposits would count again.
    if (mesh_.options.checkpoint_interval_s > 0.0 && !tail_.inLastSweep() &&
        checkpoint_.secondsSinceLast() >= mesh_.options.checkpoint_interval_s) {
      SolveStats so_far = stats;
      so_far.shooting_s += secondsSince(t_shoot);
      saveCheckpoint(so_far, secondsSince(t0), false);
    }
  }
  mesh_.tallies.stop(true);
  tail_.record(stats);
  stats.shooting_s += secondsSince(t_shoot);
}

void ShootingSolver::shoot(uint32_t shooter, double injected_flux, SolveStats& stats) {
  const bool keep_all = mesh_.options.links == LinkPolicy::all;
  const bool reuse = keep_all && kept_.known(shooter);
  std::vector<uint32_t> receivers;
  bool enclosed = false;
  const int rays = linkRays(mesh_.options, mesh_.tallies.unshotLumens()[shooter], injected_flux);
  if (mesh_.options.links == LinkPolicy::none) {
    DiscoveredLinks found = links_.discover(shooter, rays);  // found again at every shot, kept nowhere
    receivers = std::move(found.receivers);
    enclosed = found.enclosed;
  } else {
    receivers = links_.of(shooter, rays);
    enclosed = links_.enclosed(shooter);
    if (reuse) {
      receivers.clear();
      for (const auto& r : kept_.of(shooter)) receivers.push_back(r.receiver);
    }
  }
  // The transfer runs in parallel over the receivers: every hierarchy it touches is in memory first.
  mesh_.pager.pin(shooter);
  const SolverMesh::ReceiverBlocks blocks = mesh_.receiverBlocks(receivers);
  std::vector<ReceiverLinks> keep;
  const double scale = refiner_.transfer(shooter, receivers, blocks, enclosed, injected_flux,
                                reuse ? &kept_.of(shooter) : nullptr, keep_all && !reuse ? &keep : nullptr, stats);
  const std::optional<Rgb>& tail_scale = tail_.lastSweepScale();
  mesh_.forReceiverBlocks(shooter, receivers, blocks, [&](size_t li) {
    SurfaceHierarchy& h = mesh_.solution.hierarchies[receivers[li]];
    const Rgb& reflectance = mesh_.solution.surfaces[receivers[li]].reflectance;
    if (tail_scale) {
      // The last sweep brings what every sweep to come would; its unshot light is a sweep's.
      scaleGathered(h, scale * *tail_scale);
      pushPull(h, reflectance, reflectance / *tail_scale);
    } else {
      if (scale != 1.0) scaleGathered(h, scale);
      pushPull(h, reflectance);
    }
    mesh_.markDirty(receivers[li]);
  });
  clearUnshot(mesh_.solution.hierarchies[shooter]);
  mesh_.markDirty(shooter);
  mesh_.pager.release();
  if (reuse) ++stats.reused_shots;
  if (keep_all && !reuse) kept_.keep(shooter, std::move(keep), stats);
}

void ShootingSolver::saveCheckpoint(const SolveStats& stats, double elapsed_s, bool finished) {
  loop_.refined_interactions = refiner_.refinedInteractions();
  // Channel-group solves (checkpoints off) keep the luminance solve's records, as the state's.
  if (mesh_.options.checkpoint_interval_s > 0.0) unshot_light_.put(mesh_.store);
  checkpoint_.save(loop_, stats, elapsed_s, finished);
}

std::optional<SolverCheckpoint::Resumed> ShootingSolver::loadCheckpoint(SolveStats& stats) {
  const auto resumed = checkpoint_.load(loop_, links_, stats);
  if (resumed) {
    refiner_.setRefinedInteractions(loop_.refined_interactions);
    unshot_light_.get(mesh_.store);
  }
  return resumed;
}

}  // namespace rad
