// The seed's experiments redone on this machine (issue 3): each configuration is one
// `radiosity bake` of a scene in a process of its own (so its peak memory is its own), with
// the work-plane points; a converged reference bake gives the error at those points. Writes a
// Markdown table per experiment to --table (and stdout).
//
//   build/tests/bench/experiments [--scene FILE.glb] [--work DIR] [--table FILE.md]
//                                 [--only basis|geometry|strips|links] [--residual R]
//                                 [--reference '{"basis": "quadratic", ...}']
//
// Times are single runs on a shared machine: read ratios, not the third digit.
#include "engine/bake.h"
#include "jobs/process.h"
#include "tests/scenes/work_plane.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Config {
  std::string name;  // folder name and table label
  json spec;         // job spec keys on top of the experiment's defaults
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
  json plan;
};

struct Args {
  fs::path scene = fs::path(RADIOSITY_SHARED_DATA) / "scenes/classroom.glb";
  fs::path work = fs::temp_directory_path() / "radiosity-experiments";
  fs::path table;
  std::string only;
  double residual = 0.01;
  json reference;  // the reference's spec keys (--reference JSON); empty: the default below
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
    else if (flag == "--only") a.only = value();
    else if (flag == "--residual") a.residual = std::stod(value());
    else if (flag == "--reference") a.reference = json::parse(value());
    else throw std::runtime_error("unknown flag " + flag +
                                  " (valid: --scene, --work, --table, --only, --residual, --reference)");
  }
  return a;
}

void writePoints(const fs::path& path, const std::vector<rad::IlluminancePoint>& points) {
  std::ofstream out(path);
  out << "x,y,z,nx,ny,nz\n" << std::setprecision(17);
  for (const auto& p : points)
    out << p.position.x << ',' << p.position.y << ',' << p.position.z << ',' << p.normal.x << ',' << p.normal.y
        << ',' << p.normal.z << '\n';
}

std::vector<double> readLux(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  std::vector<double> lux;
  while (std::getline(in, line)) {
    const auto comma = line.rfind(',');
    if (comma != std::string::npos) lux.push_back(std::stod(line.substr(comma + 1)));
  }
  return lux;
}

Outcome runBake(const Args& args, const fs::path& points, const std::string& experiment, const Config& c) {
  const fs::path dir = args.work / experiment / c.name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path spec = dir / "job.json";
  std::ofstream(spec) << c.spec.dump(2);
  std::cerr << "experiments: " << experiment << " / " << c.name << " ..." << std::flush;
  const auto result = rad::jobs::runCommand(
      {RADIOSITY_CLI, "bake", args.scene.string(), "--out", (dir / "out").string(), "--config", spec.string(),
       "--points", points.string()},
      std::chrono::seconds(4 * 3600));
  Outcome o;
  if (result.exit_code != 0) {
    o.error = result.output.substr(0, result.output.find('\n'));
    std::cerr << " failed: " << o.error << "\n";
    return o;
  }
  json report;
  std::ifstream(dir / "out/report.json") >> report;
  o.ok = true;
  o.wall_s = report.at("wall_s").get<double>();
  o.peak_mib = report.at("memory").at("peak_rss_bytes").get<double>() / (1024.0 * 1024.0);
  o.polygons = report.at("scene").at("polygons").get<size_t>();
  const json& r = report.at("result");
  o.elements = r.at("elements").get<size_t>();
  o.leaves = r.value("leaves", size_t{0});
  o.links = r.value("top_level_links", size_t{0});
  o.rays = r.value("rays_cast", 0.0);
  o.unshot = r.at("unshot_fraction").get<double>();
  o.residual_estimate = r.value("residual_estimate", 0.0);
  o.plan = report.at("plan");
  o.lux = readLux(dir / "out/illuminance.csv");
  std::cerr << " " << std::fixed << std::setprecision(1) << o.wall_s << " s, " << o.elements << " elements\n";
  return o;
}

struct PointError {
  double rms = 0.0;  // relative: sqrt(Σ(E−E_ref)² / ΣE_ref²)
  double max = 0.0;  // largest |E−E_ref| / E_ref where E_ref is at least a tenth of the mean
};

PointError pointError(const std::vector<double>& lux, const std::vector<double>& ref) {
  PointError e;
  if (lux.size() != ref.size() || ref.empty()) return {NAN, NAN};
  double num = 0.0, den = 0.0, mean = 0.0;
  for (double r : ref) mean += r / static_cast<double>(ref.size());
  for (size_t i = 0; i < ref.size(); ++i) {
    num += (lux[i] - ref[i]) * (lux[i] - ref[i]);
    den += ref[i] * ref[i];
    if (ref[i] >= 0.1 * mean) e.max = std::max(e.max, std::abs(lux[i] - ref[i]) / ref[i]);
  }
  e.rms = den > 0.0 ? std::sqrt(num / den) : NAN;
  return e;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}
std::string percent(double v) { return std::isfinite(v) ? fixed(100.0 * v, 2) + "%" : "n/a"; }

json withDefaults(json spec, double residual) {
  if (!spec.contains("residual")) spec["residual"] = residual;
  return spec;
}

// One experiment: its rows, each a configuration, with the columns every table shares.
void runExperiment(const Args& args, const fs::path& points, const std::vector<double>& ref, std::ostream& md,
                   const std::string& id, const std::string& title, const std::vector<Config>& configs) {
  md << "\n### " << title << "\n\n";
  md << "| configuration | polygons | elements | leaves | time (s) | peak RSS (MiB) | rays | unshot | "
        "residual estimate | work-plane error (rms) | (max) |\n";
  md << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Config& c : configs) {
    const Config run{c.name, withDefaults(c.spec, args.residual)};
    const Outcome o = runBake(args, points, id, run);
    if (!o.ok) {
      md << "| " << c.name << " | refused: " << o.error << " |||||||||\n";
      continue;
    }
    const PointError e = pointError(o.lux, ref);
    md << "| " << c.name << " | " << o.polygons << " | " << o.elements << " | " << o.leaves << " | "
       << fixed(o.wall_s, 1) << " | " << fixed(o.peak_mib, 0) << " | " << fixed(o.rays / 1e6, 1) << " M | "
       << fixed(o.unshot, 4) << " | " << fixed(o.residual_estimate, 4) << " | " << percent(e.rms) << " | "
       << percent(e.max) << " |\n";
    md.flush();
  }
}

}  // namespace

int main(int argc, char** argv) try {
  const Args args = parseArgs(argc, argv);
  fs::create_directories(args.work);
  const fs::path points = args.work / "work_plane.csv";
  const auto plane = rad::test::workPlanePoints(args.scene);
  writePoints(points, plane);

  // The reference: the finest solve of the experiment's scene (quadratic basis, exact
  // visibility, a residual ten times lower and an oracle eight times finer than the default).
  const Config reference{"reference", args.reference.is_object()
                                         ? args.reference
                                         : json{{"basis", "quadratic"},
                                                {"residual", args.residual / 10.0},
                                                {"oracle_tolerance", 2.5e-5}}};
  const Outcome ref = runBake(args, points, "reference", reference);
  if (!ref.ok) throw std::runtime_error("the reference bake failed: " + ref.error);

  std::ostringstream md;
  md << "## Experiments on " << args.scene.filename().string() << "\n\n"
     << "Command: `build/tests/bench/experiments --scene " << args.scene.filename().string() << " --residual "
     << args.residual << "`. Each row is one `radiosity bake` (its own process) at residual " << args.residual
     << " unless the row says otherwise; error at " << plane.size()
     << " work-plane points (0.8 m above the floor, 0.5 m from its edges) against the reference bake ("
     << reference.spec.dump() << ": " << fixed(ref.wall_s, 1) << " s, " << ref.elements
     << " elements). Times: one run each on the 2-core development machine.\n";

  const bool all = args.only.empty();
  if (all || args.only == "basis") {
    std::vector<Config> configs;
    for (const std::string basis : {"haar", "linear", "quadratic"})
      for (const std::string vis : {"embree", "voxel", "hybrid"})
        configs.push_back({basis + " / " + vis, {{"basis", basis}, {"visibility", vis}}});
    runExperiment(args, points, ref.lux, md, "basis", "Basis × visibility", configs);
  }
  if (all || args.only == "geometry") {
    runExperiment(args, points, ref.lux, md, "geometry",
                  "Complex polygons against triangulated input, non-standard against quadtree splitting (the seed's Fig. 2)",
                  {{"1 polygons / non-standard", {{"input_geometry", "polygons"}}},
                   {"2 triangles / non-standard", {{"input_geometry", "triangles"}}},
                   {"3 polygons / quadtree", {{"input_geometry", "polygons"}, {"strip_aspect", 0}}},
                   {"4 triangles / quadtree", {{"input_geometry", "triangles"}, {"strip_aspect", 0}}}});
  }
  if (all || args.only == "strips") {
    std::vector<Config> configs;
    for (const double aspect : {1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 16.0})
      configs.push_back({"strip_aspect " + fixed(aspect, 1), {{"strip_aspect", aspect}}});
    configs.push_back({"quadtree only", {{"strip_aspect", 0}}});
    runExperiment(args, points, ref.lux, md, "strips", "Non-standard decomposition threshold (aspect ratio above which an element is cut into four strips)", configs);
  }
  if (all || args.only == "links") {
    runExperiment(args, points, ref.lux, md, "links", "Link policies and solvers",
                  {{"shooting, links none", {{"links", "none"}}},
                   {"shooting, links top", {{"links", "top"}}},
                   {"shooting, links all", {{"links", "all"}}},
                   {"gathering", {{"solver", "gathering"}}}});
  }
  std::cout << md.str();
  if (!args.table.empty()) std::ofstream(args.table) << md.str();
  return 0;
} catch (const std::exception& e) {
  std::cerr << "experiments: " << e.what() << "\n";
  return 1;
}
