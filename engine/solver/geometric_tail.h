#pragma once
// The tail of a stiff shooting solve, as Gauss–Seidel sweeps and one extrapolating sweep. Where a
// round of Southwell shooting (shots that together shoot the unshot flux the round began with)
// keeps more than kStiffRound of the unshot light (a nearly closed room of high reflectance: at
// 0.999 a round keeps 99.9% of it, and a residual of 0.05 is 3,000 rounds away), shooting goes on
// in sweeps instead: every surface holding unshot light shoots once, in index order. Sweep after
// sweep the light converges to the transport's dominant distribution, each sweep delivering q
// times the last (q per channel: the unshot flux a sweep ends with over the one it began with).
// Once the irradiance flux a sweep delivered to the surfaces is distributed as the sweep's before
// (their normalised difference, summed over the surfaces, under a tenth of the residual), the
// rest is a geometric series: one last sweep runs as the others, its unshot light as theirs, but
// with the irradiance and radiosity it deposits scaled by 1 / (1 − q). That brings every receiver
// what all the sweeps to come would, in their shapes, and the unshot light it leaves (the next
// sweep's, counted) is cleared. With `unshot_light: geometric_tail` (the default); where no round
// is stiff, or the residual comes first, the ambient estimate accounts for what is left.
#include "engine/solver/solve_stats.h"
#include "engine/solver/solver_mesh.h"

#include <cstdint>
#include <optional>
#include <vector>

namespace rad {

class GeometricTail {
 public:
  // A round that keeps more than this share of the unshot flux is stiff.
  static constexpr double kStiffRound = 0.8;

  explicit GeometricTail(SolverMesh& mesh) : mesh_(mesh) {}

  // At the start of a pass's shots, with the scene's unshot flux (lm, luminance).
  void start(double unshot_lm);
  // Who shoots next: `southwell` (the surface with the most unshot flux) until the rounds turn
  // stiff, then each surface in turn; -1 once the last sweep has shot (the solve is done).
  // `unshot_lm`: the scene's unshot flux now. Measures every surface (a pass over the
  // hierarchies) at the end of each sweep.
  int32_t choose(int32_t southwell, double unshot_lm);
  // After each shot, what it shot (lm, luminance).
  void shot(double shot_lm) { shot_in_round_ += shot_lm; }
  // During the last sweep: the factor on every deposit, per channel.
  const std::optional<Rgb>& lastSweepScale() const { return last_sweep_scale_; }
  // Once begun, the last sweep runs to its end whatever the residual says: it shoots the whole series.
  bool inLastSweep() const { return last_sweep_scale_.has_value() && !done_; }
  // The last sweep has shot: the light it left unshot is cleared, counted by its scale.
  bool extrapolated() const { return last_sweep_scale_.has_value() && done_; }
  // The sweeps run, whether the tail was extrapolated, by how much and after what change.
  void record(SolveStats& stats) const;

 private:
  struct Measure {
    std::vector<Rgb> irradiance_flux;  // per surface, lm
    Rgb unshot{0.0};                   // the scene's, lm
  };
  Measure measure() const;
  void beginSweep(double unshot_lm);
  // The next surface holding unshot light from cursor_ on; -1 at the end of the sweep.
  int32_t nextInSweep();
  // At the end of a sweep: compares its deposits with the sweep before and decides on the last.
  void endSweep();
  // After the last sweep: clears what it left unshot.
  void finish();

  SolverMesh& mesh_;
  double round_start_unshot_ = 0.0;
  double shot_in_round_ = 0.0;  // until the rounds turn stiff
  bool sweeping_ = false;
  bool done_ = false;
  uint32_t cursor_ = 0;
  double sweep_threshold_lm_ = 0.0;  // surfaces below it sit a sweep out
  std::optional<Measure> sweep_start_;
  std::optional<std::vector<double>> last_distribution_;  // the last sweep's deposits, normalised
  std::optional<Rgb> last_sweep_scale_;
  size_t sweeps_ = 0;
  double change_ = 1.0;
  double tail_flux_lm_ = 0.0;  // the irradiance flux the last sweep's scale added
};

}  // namespace rad
