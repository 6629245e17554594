#include "engine/solver/solve_stats.h"

#include <algorithm>

namespace rad {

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
  total.enclosed_shots += part.enclosed_shots;
  total.enclosed_shot_lm += part.enclosed_shot_lm;
  total.enclosed_lost_lm += part.enclosed_lost_lm;
  for (const SolveStats::ShotSum& sum : part.shot_sums)
    if (total.shot_sums.size() < SolveStats::kMaxShotSums) total.shot_sums.push_back(sum);
  total.max_power_created_lm = std::max(total.max_power_created_lm, part.max_power_created_lm);
  total.unshot_at_stop_lm += part.unshot_at_stop_lm;
  total.ambient_flux_lm += part.ambient_flux_lm;
  total.ambient_scale = std::max(total.ambient_scale, part.ambient_scale);
  total.ambient_applied = total.ambient_applied || part.ambient_applied;
  total.tail_sweeps += part.tail_sweeps;
  total.tail_extrapolated = total.tail_extrapolated || part.tail_extrapolated;
  total.tail_change = std::max(total.tail_change, part.tail_change);
  for (ConvergencePoint c : part.convergence) {
    c.t_s += t_offset;
    c.pass += pass_offset;
    total.convergence.push_back(c);
  }
}

}  // namespace rad
