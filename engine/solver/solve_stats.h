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
  // Energy accounting: the largest flux received in one shot over the flux shot (the
  // shooter's form-factor sum; quadrature next to the shooter and coincident receivers can
  // push it over 1, and the shot is then scaled back to 1), and the largest rise of the total unshot
  // power in one shot (a shot can only lower it when every reflectance is below 1).
  double max_form_factor_sum = 0.0;      // as delivered, after the conservation clamp
  double max_raw_form_factor_sum = 0.0;  // as the quadrature gave it
  uint32_t max_form_factor_surface = 0;  // the shooter of the raw maximum
  double max_power_created_lm = 0.0;
  // An enclosed shooter (every link-discovery ray hit a receiving surface) sends all its light
  // somewhere, so its form-factor sum is 1; a quadrature deficit below kClosureDeficit is
  // restored to 1 (without it a closed room of reflectance 0.999 lost a quarter of its light
  // over its thousand bounces). The largest deficit restored, and how many shots were.
  double max_closure_deficit = 0.0;
  size_t closed_shots = 0;
  std::vector<ConvergencePoint> convergence;
};

// Adds the statistics of a further solve on the same mesh (a spectral channel group) to `total`:
// counts and times summed, bounds maximised, its convergence series appended with its times
// shifted by `t_offset` and its passes by `pass_offset`.
void accumulateStats(SolveStats& total, const SolveStats& part, double t_offset, int pass_offset);

}  // namespace rad
