#pragma once
// The whole pipeline for one scene: import, plan, solve, lightmaps and reports.
#include "engine/core/types.h"
#include "engine/options.h"

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace rad {

// A point where illuminance is asked for: world position and the normal of the receiving side.
struct IlluminancePoint {
  Vec3 position{0.0};
  Vec3 normal{0.0, 1.0, 0.0};
};

// Reads a points CSV with the header x,y,z,nx,ny,nz. Throws InputError naming the file,
// the line and the problem.
std::vector<IlluminancePoint> readPointsCsv(const std::filesystem::path& path);
// Writes x,y,z,nx,ny,nz,lux rows.
void writeIlluminanceCsv(std::ostream& out, const std::vector<IlluminancePoint>& points,
                         const std::vector<double>& lux);

struct Progress {
  std::string phase;     // import, merge, visibility_build, plan, solve, lightmaps, ...
  double t_s = 0.0;      // solve: seconds since the solve began; 0 when a phase starts
  double unshot_fraction = 1.0;
  size_t elements = 0;
  size_t shots = 0;
};
using ProgressCallback = std::function<void(const Progress&)>;

struct BakeSummary {
  size_t input_triangles = 0;
  size_t polygons = 0;
  size_t surfaces = 0;
  size_t elements = 0;
  size_t top_level_links = 0;
  size_t stored_links = 0;  // --links all and gathering: refined links kept
  size_t stored_link_bytes = 0;
  int iterations = 0;       // gathering: Gauss–Seidel sweeps
  uint64_t rays_cast = 0;
  double unshot_fraction = 1.0;
  double residual_estimate = 0.0;
  double wall_s = 0.0;
  size_t peak_rss_bytes = 0;
  bool converged = false;  // reached the residual (not stopped by the time limit)
  std::string spectral;    // the representation light was carried in, and why
  std::vector<std::string> warnings;
};

// Bakes `scene` into `out_dir` (scene.glb, lightmaps/*.exr, report.json, convergence.svg,
// preview.png, and illuminance.csv when `points` is not empty). Throws InputError on bad input.
BakeSummary bake(const std::filesystem::path& scene, const std::filesystem::path& out_dir,
                 const BakeOptions& options, const std::vector<IlluminancePoint>& points = {},
                 const ProgressCallback& progress = {});

// Files of an output folder that are the bake's own state, not results: the checkpoint store
// and the resume file (which holds the machine's paths). The job server does not serve them.
bool isBakeStateFile(std::string_view name);

// Total illuminance (lux) at points, from a finished bake directory.
std::vector<double> illuminanceFromBake(const std::filesystem::path& bake_dir,
                                        const std::vector<IlluminancePoint>& points,
                                        GatherScope scope = GatherScope::seen);

}  // namespace rad
