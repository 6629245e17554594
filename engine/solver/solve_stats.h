#pragma once
// What a solve reports: its counts, times, energy accounting and convergence series.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rad {

struct ConvergencePoint {
  double t_s = 0.0;
  double residual = 1.0;         // the unshot fraction: the stopping criterion
  double unshot_fraction = 1.0;
  size_t elements = 0;
  size_t rss_bytes = 0;
  int pass = 1;  // each pass restarts from the emission on the mesh the last one refined
};

struct SolveStats {
  size_t shots = 0;
  int passes = 0;  // solves run; the last ran on the mesh the one before it left unchanged
  size_t top_level_links = 0;       // stored (0 with --links none)
  size_t refined_interactions = 0;  // computed (and discarded unless kept)
  // --links all and gathering: the refined interactions kept (the largest set held at once:
  // each pass or round starts them again) and their bytes; shots that reused kept ones.
  size_t stored_links = 0;
  size_t stored_link_bytes = 0;
  size_t reused_shots = 0;
  int iterations = 0;  // gathering: Gauss–Seidel sweeps, over every round
  double injected_flux_lm = 0.0;    // emitted plus first reflection of direct light
  double direct_s = 0.0;
  size_t direct_light_pairs = 0;  // (surface, punctual light) pairs evaluated after culling
  double shooting_s = 0.0;
  bool converged = false;
  bool stopped_by_time = false;
  // Under a memory budget (setMeshByteLimit): the mesh stopped growing, at this many elements.
  bool mesh_frozen_by_budget = false;
  size_t mesh_frozen_at_elements = 0;
  // The direct pass's element size over the unbounded one's (1; 2, 4, ... when it started
  // again coarser to fit the budget).
  double direct_coarsening = 1.0;
  // Energy accounting, from each shot's raw form-factor sum: the flux its receivers got over the
  // flux it shot, as the quadrature gave it, before any rescale. A sum over 1 is scaled back to 1
  // (quadrature next to the shooter and coincident receivers can overshoot; a shot must never
  // create light), so the delivered maximum is at most 1 by construction: the raw figures are
  // the ones a wrong kernel moves. The gathering solver records its sources' link sums the same way.
  double max_form_factor_sum = 0.0;      // as delivered, after the conservation clamp
  double max_raw_form_factor_sum = 0.0;  // as the quadrature gave it
  uint32_t max_form_factor_surface = 0;  // the shooter of the raw maximum
  // The largest rise of the total unshot power in one shot (a shot can only lower it when every
  // reflectance is below 1). Shooting only.
  double max_power_created_lm = 0.0;
  // The light still unshot when shooting stopped (lm, luminance) and, with the ambient estimate
  // (solver/unshot_light.h), the flux it added and U / (P0 − U), its share of the
  // interreflection so far. Shooting only.
  double unshot_at_stop_lm = 0.0;
  double ambient_flux_lm = 0.0;
  double ambient_scale = 0.0;
  bool ambient_applied = false;
  // Where the rounds kept most of the unshot light (solver/geometric_tail.h): the sweeps run,
  // whether the last one extrapolated the tail (its scale in ambient_scale), and the change of
  // the sweeps' distribution before it.
  size_t tail_sweeps = 0;
  bool tail_extrapolated = false;
  double tail_change = 0.0;
  // An enclosed shooter (every link-discovery ray hit a receiving surface) sends all its light
  // somewhere, so its raw sum is 1 up to quadrature. The largest 1 − raw sum of an enclosed
  // shot, whatever its size (enclosed_shots counts them); the shooting solver restores deficits
  // below kClosureDeficit to 1 (closed_shots): without it a closed room of reflectance 0.999 lost
  // a quarter of its light over its thousand bounces.
  double max_closure_deficit = 0.0;
  // The flux enclosed shots shot, and what of it they lost (deficit × flux, after any restore):
  // the largest deficit can be a chair leg's; this is what the answer misses.
  double enclosed_shot_lm = 0.0;
  double enclosed_lost_lm = 0.0;
  size_t enclosed_shots = 0;
  size_t closed_shots = 0;
  // The first kMaxShotSums shots' raw sums, in order (a surface's first shot from its emission
  // has a closed form in an open room); not kept across a resume.
  struct ShotSum {
    uint32_t surface = 0;
    double raw_sum = 0.0;
    bool enclosed = false;
  };
  static constexpr size_t kMaxShotSums = 4096;
  std::vector<ShotSum> shot_sums;
  std::vector<ConvergencePoint> convergence;
};

// Adds the statistics of a further solve on the same mesh (a spectral channel group) to `total`:
// counts and times summed, bounds maximised, its convergence series appended with its times
// shifted by `t_offset` and its passes by `pass_offset`.
void accumulateStats(SolveStats& total, const SolveStats& part, double t_offset, int pass_offset);

}  // namespace rad
