#include "tests/bench/bake_runner.h"

#include "jobs/process.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace rad::bench {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

Outcome readOutcome(const fs::path& dir) {
  json report;
  std::ifstream(dir / "out/report.json") >> report;
  Outcome o;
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
  return o;
}

}  // namespace

Outcome runBake(const fs::path& scene, const fs::path& work, const fs::path& points, const std::string& experiment,
                const Config& c, const std::vector<std::string>& extra_args, bool reuse) {
  const fs::path dir = work / experiment / c.name;
  std::cerr << "bench: " << experiment << " / " << c.name << " ..." << std::flush;
  if (reuse && fs::exists(dir / "out/report.json") && fs::exists(dir / "out/illuminance.csv")) {
    std::cerr << " reused\n";
    return readOutcome(dir);
  }
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path spec = dir / "job.json";
  std::ofstream(spec) << c.spec.dump(2);
  std::vector<std::string> command{RADIOSITY_CLI, "bake", scene.string(), "--out", (dir / "out").string(),
                                   "--config", spec.string(), "--points", points.string()};
  command.insert(command.end(), extra_args.begin(), extra_args.end());
  const auto result = rad::jobs::runCommand(command, std::chrono::seconds(4 * 3600));
  if (result.exit_code != 0) {
    Outcome o;
    o.error = result.output.substr(0, result.output.find('\n'));
    std::cerr << " failed: " << o.error << "\n";
    return o;
  }
  Outcome o = readOutcome(dir);
  std::cerr << " " << std::fixed << std::setprecision(1) << o.wall_s << " s, " << o.elements << " elements\n";
  return o;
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

}  // namespace rad::bench
