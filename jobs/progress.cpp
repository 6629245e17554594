#include "jobs/progress.h"

#include <cmath>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace rad::jobs {
namespace {

constexpr auto kMinInterval = std::chrono::milliseconds(250);
// The series kept in the progress file is thinned to at most this many points.
constexpr size_t kMaxSeries = 256;

void thin(std::vector<SeriesPoint>& series) {
  if (series.size() <= kMaxSeries) return;
  std::vector<SeriesPoint> kept;
  for (size_t i = 0; i < series.size(); i += 2) kept.push_back(series[i]);
  if (kept.back().t_s != series.back().t_s) kept.push_back(series.back());
  series = std::move(kept);
}

}  // namespace

std::optional<double> estimateSecondsLeft(const std::vector<SeriesPoint>& series, double target) {
  if (series.size() < 3 || !(target > 0.0)) return std::nullopt;
  const double current = series.back().unshot_fraction;
  if (current <= target) return 0.0;
  // Least squares of log(unshot) against t over the later half.
  const size_t first = series.size() / 2;
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (size_t i = first; i < series.size(); ++i) {
    if (!(series[i].unshot_fraction > 0.0)) continue;
    const double t = series[i].t_s;
    const double y = std::log(series[i].unshot_fraction);
    n += 1;
    st += t;
    sy += y;
    stt += t * t;
    sty += t * y;
  }
  const double denominator = n * stt - st * st;
  if (n < 2 || !(std::abs(denominator) > 0.0)) return std::nullopt;
  const double slope = (n * sty - st * sy) / denominator;
  if (!(slope < 0.0)) return std::nullopt;
  const double left = (std::log(target) - std::log(current)) / slope;
  return std::isfinite(left) ? std::optional<double>(std::max(0.0, left)) : std::nullopt;
}

ProgressTracker::ProgressTracker(std::filesystem::path file, double target_residual)
    : file_(std::move(file)), target_(target_residual) {}

void ProgressTracker::update(const Progress& progress) {
  const std::scoped_lock lock(mutex_);
  const bool new_phase = progress.phase != phase_;
  phase_ = progress.phase;
  if (progress.phase == "solve") {
    last_ = progress;
    series_.push_back({progress.t_s, progress.unshot_fraction});
    thin(series_);
  }
  const auto now = std::chrono::steady_clock::now();
  if (file_.empty() || (!new_phase && now - last_write_ < kMinInterval)) return;
  last_write_ = now;
  writeLocked();
}

void ProgressTracker::finish() {
  const std::scoped_lock lock(mutex_);
  phase_ = "done";
  if (!file_.empty()) writeLocked();
}

nlohmann::json ProgressTracker::snapshot() const {
  const std::scoped_lock lock(mutex_);
  return snapshotLocked();
}

nlohmann::json ProgressTracker::snapshotLocked() const {
  nlohmann::json series = nlohmann::json::array();
  for (const auto& p : series_) series.push_back({{"t_s", p.t_s}, {"unshot_fraction", p.unshot_fraction}});
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  nlohmann::json j = {{"phase", phase_},
                      {"elapsed_s", elapsed},
                      {"target_residual", target_},
                      {"unshot_fraction", series_.empty() ? 1.0 : last_.unshot_fraction},
                      {"elements", last_.elements},
                      {"shots", last_.shots},
                      {"series", std::move(series)}};
  const auto left = phase_ == "solve" ? estimateSecondsLeft(series_, target_) : std::nullopt;
  j["solve_eta_s"] = left ? nlohmann::json(*left) : nlohmann::json(nullptr);
  return j;
}

void ProgressTracker::writeLocked() const {
  try {
    writeFileAtomically(file_, snapshotLocked().dump());
  } catch (const std::exception&) {
    // Progress is advisory: a full disk must not fail the bake that is writing its results.
  }
}

void writeFileAtomically(const std::filesystem::path& path, const std::string& text) {
  const auto temporary = std::filesystem::path(path).concat(".tmp");
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(temporary.string() + ": cannot write");
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace rad::jobs
