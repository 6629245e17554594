#pragma once
// What a bake returns to its caller: the counts the command line prints, and the warnings.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace rad {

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

}  // namespace rad
