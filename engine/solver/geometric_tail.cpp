#include "engine/solver/geometric_tail.h"

#include "engine/mesh/hierarchy.h"

#include <cmath>

namespace rad {
namespace {

// A surface with less than this share of the scene's unshot flux sits a sweep out.
constexpr double kSweepShare = 1e-9;

}  // namespace

void GeometricTail::start(double unshot_lm) {
  round_start_unshot_ = unshot_lm;
  shot_in_round_ = 0.0;
  sweeping_ = false;
  done_ = false;
  cursor_ = 0;
  sweep_start_.reset();
  last_distribution_.reset();
  last_sweep_scale_.reset();
  sweeps_ = 0;
  change_ = 1.0;
  tail_flux_lm_ = 0.0;
}

GeometricTail::Measure GeometricTail::measure() const {
  Measure m;
  mesh_.measureFluxes(m.irradiance_flux, m.unshot);
  return m;
}

void GeometricTail::beginSweep(double unshot_lm) {
  cursor_ = 0;
  sweep_threshold_lm_ = kSweepShare * unshot_lm;
}

int32_t GeometricTail::nextInSweep() {
  const std::vector<double>& unshot = mesh_.tallies.unshotLumens();
  while (cursor_ < unshot.size() && !(unshot[cursor_] > sweep_threshold_lm_)) ++cursor_;
  return cursor_ < unshot.size() ? static_cast<int32_t>(cursor_++) : -1;
}

void GeometricTail::endSweep() {
  ++sweeps_;
  Measure now = measure();
  const Measure& before = *sweep_start_;
  std::vector<double> distribution(now.irradiance_flux.size());
  double delivered = 0.0;
  for (size_t s = 0; s < distribution.size(); ++s) {
    distribution[s] = std::max(luminance(now.irradiance_flux[s] - before.irradiance_flux[s]), 0.0);
    delivered += distribution[s];
  }
  Rgb q(0.0);
  bool geometric = delivered > 0.0;
  for (int c = 0; c < 3; ++c) {
    q[c] = before.unshot[c] > 0.0 ? now.unshot[c] / before.unshot[c] : 0.0;
    geometric = geometric && q[c] >= 0.0 && q[c] < 1.0;
  }
  if (geometric) {
    for (double& d : distribution) d /= delivered;
    if (last_distribution_) {
      double difference = 0.0;
      for (size_t s = 0; s < distribution.size(); ++s) difference += std::abs(distribution[s] - (*last_distribution_)[s]);
      change_ = 0.5 * difference;
      if (change_ <= 0.1 * residualOf(mesh_.options))
        last_sweep_scale_ = Rgb(1.0 / (1.0 - q.r), 1.0 / (1.0 - q.g), 1.0 / (1.0 - q.b));
    }
    last_distribution_ = std::move(distribution);
  } else {
    last_distribution_.reset();
  }
  sweep_start_ = std::move(now);
}

int32_t GeometricTail::choose(int32_t southwell, double unshot_lm) {
  if (mesh_.options.unshot_light != UnshotLight::geometric_tail || done_) return done_ ? -1 : southwell;
  if (southwell < 0) {
    if (inLastSweep()) finish();
    return -1;
  }
  if (!sweeping_) {
    if (shot_in_round_ < round_start_unshot_ || !(round_start_unshot_ > 0.0)) return southwell;
    const bool stiff = unshot_lm > kStiffRound * round_start_unshot_;
    round_start_unshot_ = unshot_lm;
    shot_in_round_ = 0.0;
    if (!stiff) return southwell;
    sweeping_ = true;
    sweep_start_ = measure();
    beginSweep(unshot_lm);
  }
  int32_t next = nextInSweep();
  if (next >= 0) return next;
  // A sweep has ended: the last one ends the solve; any other is compared with the one before.
  if (last_sweep_scale_) {
    finish();
    return -1;
  }
  endSweep();
  beginSweep(unshot_lm);
  next = nextInSweep();
  if (next < 0) done_ = true;
  return next;
}

void GeometricTail::finish() {
  // What the scale added over the last sweep's own deposits: the sweeps to come.
  const Measure now = measure();
  Rgb delivered(0.0);
  for (size_t s = 0; s < now.irradiance_flux.size(); ++s)
    delivered += now.irradiance_flux[s] - sweep_start_->irradiance_flux[s];
  tail_flux_lm_ = luminance(delivered * (Rgb(1.0) - Rgb(1.0) / *last_sweep_scale_));
  // The light the last sweep left unshot is the next sweep's, which its scale has counted.
  for (uint32_t s = 0; s < mesh_.solution.surfaces.size(); ++s) {
    if (!(mesh_.tallies.unshotLumens()[s] > 0.0)) continue;
    mesh_.pager.pin(s);
    clearUnshot(mesh_.solution.hierarchies[s]);
    mesh_.markDirty(s);
    mesh_.pager.release();
  }
  done_ = true;
}

void GeometricTail::record(SolveStats& stats) const {
  stats.tail_sweeps += sweeps_;
  // Of the last pass: the answer is that pass's.
  stats.tail_extrapolated = extrapolated();
  if (!stats.tail_extrapolated) return;
  stats.tail_change = change_;
  stats.ambient_scale = luminance(*last_sweep_scale_);
  stats.ambient_flux_lm = tail_flux_lm_;
}

}  // namespace rad
