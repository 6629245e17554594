// Error against run time, the way the seed compares algorithms over time: each chosen
// configuration (bases, visibility, link policies, solvers, spectral representations) is one
// `radiosity bake --points-series` of a scene, which records the illuminance at the calculation
// points as its solve goes; each record's error against a converged reference bake gives the
// configuration's error-against-time curve. Writes a Markdown table and one SVG plot.
//
//   build/tests/bench/error_vs_time [--scene FILE] [--work DIR] [--table FILE.md] [--svg FILE.svg]
//                                   [--height M] [--margin M] [--residual R] [--reuse]
//
// The default scene is the Cornell box with its measured spectra (the spectral rows need them),
// its points a 10 × 10 grid 0.1 m over the floor. Times are solve times (the direct pass
// included, the recording excluded), one run each on a shared machine: read ratios.
#include "engine/output/convergence_svg.h"
#include "tests/bench/bake_runner.h"
#include "tests/scenes/work_plane.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace rad::bench;

struct Args {
  fs::path scene = fs::path(RADIOSITY_TEST_DATA) / "scenes/cornell_box.gltf";
  fs::path work = fs::temp_directory_path() / "radiosity-error-vs-time";
  fs::path table, svg;
  double height = 0.1, margin = 0.05;
  double residual = 1e-3;
  bool reuse = false;
};

Args parseArgs(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(flag + ": needs a value");
      return argv[++i];
    };
    if (flag == "--scene") a.scene = value();
    else if (flag == "--work") a.work = value();
    else if (flag == "--table") a.table = value();
    else if (flag == "--svg") a.svg = value();
    else if (flag == "--height") a.height = std::stod(value());
    else if (flag == "--margin") a.margin = std::stod(value());
    else if (flag == "--residual") a.residual = std::stod(value());
    else if (flag == "--reuse") a.reuse = true;
    else throw std::runtime_error("unknown flag " + flag +
                                  " (valid: --scene, --work, --table, --svg, --height, --margin, --residual, --reuse)");
  }
  return a;
}

// The Cornell box's measured spectra, for every configuration (RGB ones project them).
json cornellSpectra() {
  const std::string dir = std::string(RADIOSITY_TEST_DATA) + "/spectra/";
  return {{"material:white", dir + "cornell_box_reflectance.csv#white"},
          {"material:red", dir + "cornell_box_reflectance.csv#red"},
          {"material:green", dir + "cornell_box_reflectance.csv#green"},
          {"light:light", dir + "cornell_box_light.csv"}};
}

struct Record {
  double t_s = 0.0;
  double unshot = 0.0;
  PointError error;
};

// illuminance_series.csv: t_s, unshot_fraction, then the points' lux.
std::vector<Record> readSeries(const fs::path& csv, const std::vector<double>& ref) {
  std::ifstream in(csv);
  if (!in) throw std::runtime_error(csv.string() + ": missing");
  std::string line;
  std::getline(in, line);
  std::vector<Record> records;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    std::vector<double> values;
    while (std::getline(row, cell, ',')) values.push_back(std::stod(cell));
    if (values.size() < 2) continue;
    const std::vector<double> lux(values.begin() + 2, values.end());
    records.push_back({values[0], values[1], pointError(lux, ref)});
  }
  return records;
}

// The first solve time at which the rms error is at most `level` (NaN: never).
double timeTo(const std::vector<Record>& records, double level) {
  for (const Record& r : records)
    if (r.error.rms <= level) return r.t_s;
  return NAN;
}

std::string seconds(double t) { return std::isfinite(t) ? fixed(t, t < 10 ? 2 : 1) : "—"; }

}  // namespace

int main(int argc, char** argv) try {
  const Args args = parseArgs(argc, argv);
  fs::create_directories(args.work);
  const fs::path points = args.work / "points.csv";
  const auto grid = rad::test::workPlanePoints(args.scene, args.height, 10, 10, args.margin);
  writePoints(points, grid);
  const bool cornell = args.scene.filename() == "cornell_box.gltf";
  const json spectra = cornell ? cornellSpectra() : json::object();
  const auto withScene = [&](json spec) {
    if (!spectra.empty()) spec["spectra"] = spectra;
    if (!spec.contains("residual")) spec["residual"] = args.residual;
    return spec;
  };

  // The reference: quadratic, exact visibility, a residual ten times lower than the rows'
  // and an oracle four times finer; where the scene has spectra, in 16 bands of 25 nm (the
  // Cornell spectra are smooth; each group of three bands is a solve of its own).
  json reference_spec = {{"basis", "quadratic"}, {"residual", args.residual / 10.0}, {"oracle_tolerance", 5e-5}};
  if (cornell) {
    reference_spec["spectral"] = "bands";
    reference_spec["bands"] = 16;
  }
  const Config reference{"reference", withScene(reference_spec)};
  const Outcome ref = runBake(args.scene, args.work, points, "reference", reference, {}, args.reuse);
  if (!ref.ok) throw std::runtime_error("the reference bake failed: " + ref.error);

  std::vector<Config> configs = {
      {"haar", {{"basis", "haar"}}},
      {"linear", {{"basis", "linear"}}},
      {"quadratic", {{"basis", "quadratic"}}},
      {"haar, voxel", {{"visibility", "voxel"}}},
      {"haar, hybrid", {{"visibility", "hybrid"}}},
      {"haar, links none", {{"links", "none"}}},
      {"haar, links all", {{"links", "all"}}},
      {"haar, gathering", {{"solver", "gathering"}}},
  };
  if (cornell) {
    configs.push_back({"haar, four_sample", {{"spectral", "four_sample"}}});
    configs.push_back({"haar, bands", {{"spectral", "bands"}}});
  }

  std::ostringstream md;
  md << "## Error against run time on " << args.scene.filename().string() << "\n\n"
     << "Command: `build/tests/bench/error_vs_time"
     << (cornell ? "" : " --scene " + args.scene.filename().string()) << "`. Each row is one `radiosity bake "
     << "--points-series` at residual " << args.residual << " (its own process), which records the illuminance at "
     << grid.size() << " points (" << args.height << " m over the floor, " << args.margin
     << " m from its edges) while it solves; the error is the rms over the points against the reference ("
     << reference.spec.dump() << ": " << fixed(ref.wall_s, 1) << " s, " << ref.elements << " elements)"
     << (cornell ? ", which solves the measured spectra in bands; every row but the spectral ones runs in RGB "
                   "(--spectral rgb), so that it records its curve, and its error includes RGB's own" : "")
     << ". Times are solve times (direct pass included); a spectral row records its final answer only.\n\n"
     << "| configuration | time to 10% | 5% | 2% | 1% | solve time (s) | final residual | final error (rms) | (max) |"
     << " elements | peak RSS (MiB) |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  std::vector<rad::NamedSeries> plot;
  for (const Config& c : configs) {
    Config run{c.name, withScene(c.spec)};
    // With the measured spectra a bake would pick bands by itself, and a spectral bake records
    // its final answer only: the solver rows run in RGB, so that each records its curve.
    if (cornell && !run.spec.contains("spectral")) run.spec["spectral"] = "rgb";
    const Outcome o = runBake(args.scene, args.work, points, "runs", run, {"--points-series"}, args.reuse);
    if (!o.ok) {
      md << "| " << c.name << " | refused: " << o.error << " ||||||||||\n";
      continue;
    }
    const std::vector<Record> records =
        readSeries(args.work / "runs" / c.name / "out/illuminance_series.csv", ref.lux);
    if (records.empty()) throw std::runtime_error(c.name + ": the bake recorded no illuminance");
    const Record& last = records.back();
    md << "| " << c.name << " | " << seconds(timeTo(records, 0.10)) << " | " << seconds(timeTo(records, 0.05))
       << " | " << seconds(timeTo(records, 0.02)) << " | " << seconds(timeTo(records, 0.01)) << " | "
       << seconds(last.t_s) << " | " << fixed(last.unshot, 4) << " | " << percent(last.error.rms) << " | "
       << percent(last.error.max) << " | " << o.elements << " | " << fixed(o.peak_mib, 0) << " |\n";
    rad::NamedSeries s{c.name, {}};
    for (const Record& r : records) s.samples.push_back({r.t_s, r.error.rms});
    plot.push_back(std::move(s));
    // Each configuration's curve as data, beside the plot.
    std::ofstream curve(args.work / "runs" / c.name / "error_vs_time.csv");
    curve << "t_s,unshot_fraction,rms_error,max_error\n";
    for (const Record& r : records) curve << r.t_s << ',' << r.unshot << ',' << r.error.rms << ',' << r.error.max << '\n';
  }
  std::cout << md.str();
  if (!args.table.empty()) std::ofstream(args.table) << md.str();
  const std::string svg = rad::convergenceSvg(plot, "Error against run time: " + args.scene.filename().string(),
                                              "calculation-point error (rms)");
  std::ofstream(args.svg.empty() ? args.work / "error_vs_time.svg" : args.svg) << svg;
  return 0;
} catch (const std::exception& e) {
  std::cerr << "error_vs_time: " << e.what() << "\n";
  return 1;
}
