#pragma once
// Progress of one bake as the job runner and its clients see it: the phase, the unshot fraction
// against the target residual, elapsed time, an estimate of the time left, and the convergence
// series so far. A bake writes it to a JSON file (atomically, so a reader never sees half of it);
// the runner reads that file into the job database.
#include "engine/bake.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace rad::jobs {

struct SeriesPoint {
  double t_s = 0.0;
  double unshot_fraction = 1.0;
};

// Seconds until the unshot fraction reaches `target`, from a log-linear fit of the later half of
// the series (shooting converges roughly geometrically). Nothing while the series is too short
// or not falling.
std::optional<double> estimateSecondsLeft(const std::vector<SeriesPoint>& series, double target);

class ProgressTracker {
 public:
  // `file` empty: track only. `target_residual` is the bake's --residual.
  ProgressTracker(std::filesystem::path file, double target_residual);

  // Thread-safe. Writes the file at most every `min_interval` and at every phase change.
  void update(const Progress& progress);
  // Writes the final state (phase "done").
  void finish();
  nlohmann::json snapshot() const;

 private:
  nlohmann::json snapshotLocked() const;
  void writeLocked() const;

  std::filesystem::path file_;
  double target_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_write_{};
  mutable std::mutex mutex_;
  std::string phase_ = "starting";
  Progress last_{};
  std::vector<SeriesPoint> series_;
};

// Replaces `path` with `text` by writing a sibling file and renaming it over.
void writeFileAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace rad::jobs
