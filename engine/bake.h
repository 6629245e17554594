#pragma once
// The whole pipeline for one scene: import, plan, solve, lightmaps and reports.
#include "engine/core/types.h"
#include "engine/options.h"
#include "engine/output/bake_summary.h"
#include "engine/output/points_csv.h"

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rad {

struct Progress {
  std::string phase;     // import, merge, visibility_build, plan, solve, lightmaps, ...
  double t_s = 0.0;      // solve: seconds since the solve began; 0 when a phase starts
  double unshot_fraction = 1.0;
  size_t elements = 0;
  size_t shots = 0;
};
using ProgressCallback = std::function<void(const Progress&)>;

// Bakes `scene` into `out_dir` (scene.glb, lightmaps/*.exr, report.json, convergence.svg,
// preview.png, and illuminance.csv when `points` is not empty). Throws InputError on bad input.
// A program holds a ProcessSettings (engine/core/process_settings.h) around it; without one,
// bake() limits the threads to options.threads itself, for the bake's duration.
BakeSummary bake(const std::filesystem::path& scene, const std::filesystem::path& out_dir,
                 const BakeOptions& options, const std::vector<IlluminancePoint>& points = {},
                 const ProgressCallback& progress = {});

// Files of an output folder that are the bake's own state, not results: the checkpoint store
// and the resume file (jobs/resume_record.h; it holds the machine's paths). The job server
// does not serve them.
constexpr bool isBakeStateFile(std::string_view name) {
  return name == "resume.json" || name == "resume.json.tmp" || name.starts_with("checkpoint.sqlite");
}

// Light groups and their weights: a mix of a bake's groups (its spec's light_groups).
using LightMix = std::vector<std::pair<std::string, double>>;

// Total illuminance (lux) at points, from a finished bake directory; with a mix, the weighted sum
// of the named groups' illuminance instead of the all-on bake's.
std::vector<double> illuminanceFromBake(const std::filesystem::path& bake_dir,
                                        const std::vector<IlluminancePoint>& points,
                                        QueryScope scope = QueryScope::seen, const LightMix& mix = {});

}  // namespace rad
