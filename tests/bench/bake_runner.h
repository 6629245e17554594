#pragma once
// The benches that drive `radiosity bake` (experiments, error_vs_time): one configuration is
// one bake in a process of its own (so its peak memory is its own), with calculation points;
// its report and illuminance come back as an Outcome, compared with a reference's.
#include "engine/bake.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace rad::bench {

struct Config {
  std::string name;       // folder name and table label
  nlohmann::json spec;    // job spec keys
};

struct Outcome {
  bool ok = false;
  std::string error;
  double wall_s = 0.0;
  double peak_mib = 0.0;
  size_t polygons = 0;
  size_t elements = 0;
  size_t leaves = 0;
  size_t links = 0;
  double rays = 0.0;
  double unshot = 0.0;
  double residual_estimate = 0.0;
  std::vector<double> lux;
  nlohmann::json plan;
};

// Bakes `scene` with `c.spec` into work/experiment/c.name/out (emptied first), with the points
// file and any `extra_args` for the command line. A failed bake is an Outcome with its error.
// With `reuse`, a finished bake already in that folder (its report.json and illuminance.csv)
// is read instead of run again.
Outcome runBake(const std::filesystem::path& scene, const std::filesystem::path& work,
                const std::filesystem::path& points, const std::string& experiment, const Config& c,
                const std::vector<std::string>& extra_args = {}, bool reuse = false);

void writePoints(const std::filesystem::path& path, const std::vector<IlluminancePoint>& points);
// The last column of an illuminance CSV (a header line, then one point a line).
std::vector<double> readLux(const std::filesystem::path& csv);

struct PointError {
  double rms = 0.0;  // relative: sqrt(Σ(E−E_ref)² / ΣE_ref²)
  double max = 0.0;  // largest |E−E_ref| / E_ref where E_ref is at least a tenth of the mean
};
// NaN when the two differ in length or the reference is empty.
PointError pointError(const std::vector<double>& lux, const std::vector<double>& ref);

std::string fixed(double v, int digits);
std::string percent(double v);  // "1.23%", "n/a" when not finite

}  // namespace rad::bench
