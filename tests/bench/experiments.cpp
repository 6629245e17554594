// The seed's experiments redone on this machine: each configuration is one
// `radiosity bake` of a scene in a process of its own (so its peak memory is its own), with
// the work-plane points; a converged reference bake gives the error at those points. Writes a
// Markdown table per experiment to --table (and stdout).
//
//   build/tests/bench/experiments [--scene FILE.glb] [--work DIR] [--table FILE.md]
//                                 [--only basis|geometry|strips|links] [--residual R]
//                                 [--reference '{"basis": "quadratic", ...}'] [--reuse]
//
// Times are single runs on a shared machine: read ratios, not the third digit.
#include "tests/bench/bake_runner.h"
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
using namespace rad::bench;

struct Args {
  fs::path scene = fs::path(RADIOSITY_TEST_DATA) / "scenes/classroom.glb";
  fs::path work = fs::temp_directory_path() / "radiosity-experiments";
  fs::path table;
  std::string only;
  double residual = 0.01;
  json reference;  // the reference's spec keys (--reference JSON); empty: the default below
  bool reuse = false;  // --reuse: read bakes already finished in --work instead of running them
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
    else if (flag == "--reuse") a.reuse = true;
    else throw std::runtime_error("unknown flag " + flag +
                                  " (valid: --scene, --work, --table, --only, --residual, --reference, --reuse)");
  }
  return a;
}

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
    const Outcome o = runBake(args.scene, args.work, points, id, run);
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
  // --reuse takes a reference already baked (it is the longest bake by far).
  const Outcome ref = runBake(args.scene, args.work, points, "reference", reference, {}, args.reuse);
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
