// What light groups cost, against N bakes, on two scenes baked with default options, N = 0 (no
// groups), 1, 2, 4, 8:
//   - the classroom's ceiling panels cut into N circuits (tests/scenes/classroom_circuits.h: the
//     rows, the panels, the half panels), a circuit a group;
//   - the generated office building (RADIOSITY_BENCH_TRIANGLES triangles, default 10,000: 44 IES
//     luminaires in 22 lit rooms), its rooms' luminaires dealt round-robin into N circuits.
// Prints the wall time, the all-on solve's, the groups' and the lightmaps' phases, the groups'
// shots, the peak RSS (the process's: run one argument at a time with --benchmark_filter for each
// one's own peak) and, when N = 0 ran before in the process, the bake's wall time over N times
// the N = 0 bake's (bakes_share: what the groups cost against baking each circuit apart).
// Target: N groups cost much less than N bakes (a group solves on the frozen mesh, with its links
// stored; one group is the all-on answer itself). Numbers are printed, not asserted.
#include "engine/bake.h"
#include "tests/scenes/building_generator.h"
#include "tests/scenes/classroom_circuits.h"

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path& buildingScene() {
  static const fs::path scene = [] {
    rad::scenes::BuildingSpec spec;
    if (const char* t = std::getenv("RADIOSITY_BENCH_TRIANGLES")) spec.target_triangles = std::strtoull(t, nullptr, 10);
    const fs::path out = fs::temp_directory_path() / ("radiosity-groups-bench-" + std::to_string(::getpid()) + ".glb");
    rad::scenes::writeBuildingGlb(rad::scenes::planBuilding(spec), out);
    return out;
  }();
  return scene;
}

// The glb's luminaire node names, in node order.
std::vector<std::string> luminaireNodes(const fs::path& glb) {
  std::ifstream in(glb, std::ios::binary);
  char header[20];
  in.read(header, sizeof(header));
  uint32_t length = 0;
  std::memcpy(&length, header + 12, 4);
  std::string text(length, '\0');
  in.read(text.data(), length);
  const json doc = json::parse(text);  // held: a range over a temporary's member would dangle
  std::vector<std::string> names;
  for (const json& node : doc["nodes"])
    if (node.value("name", std::string()).find("luminaire") != std::string::npos) names.push_back(node["name"]);
  return names;
}

// Bakes `scene` with `options` and prints what it cost. `one_bake_s` holds the N = 0 bake's wall
// time of the same scene once it has run.
void bakeAndCount(benchmark::State& state, const fs::path& scene, const rad::BakeOptions& options, double& one_bake_s) {
  const size_t groups = options.light_groups.groups.size();
  const fs::path out = fs::temp_directory_path() / ("radiosity-groups-bench-" + std::to_string(::getpid()));
  rad::BakeSummary summary;
  for (auto _ : state) {
    summary = rad::bake(scene, out, options);
    benchmark::DoNotOptimize(summary);
  }
  const json report = json::parse(std::ifstream(out / "report.json"));
  std::map<std::string, double> wall;
  for (const json& phase : report["timings"]) wall[phase["phase"].get<std::string>()] = phase["wall_s"].get<double>();
  double group_shots = 0.0;
  for (const json& g : report.value("light_groups", json::array())) group_shots += g["shots"].get<double>();
  fs::remove_all(out);
  if (groups == 0) one_bake_s = summary.wall_s;
  if (groups > 0 && one_bake_s > 0.0) state.counters["bakes_share"] = summary.wall_s / (static_cast<double>(groups) * one_bake_s);
  state.counters["wall_s"] = summary.wall_s;
  state.counters["solve_s"] = wall["solve"];
  state.counters["groups_s"] = wall["light_groups"];
  state.counters["lightmaps_s"] = wall["lightmaps"];
  state.counters["lighting_s"] = wall["lighting"];
  state.counters["shots"] = static_cast<double>(report["result"]["shots"].get<size_t>());
  state.counters["group_shots"] = group_shots;
  state.counters["elements"] = static_cast<double>(summary.elements);
  state.counters["peak_rss_MiB"] = static_cast<double>(summary.peak_rss_bytes) / (1024.0 * 1024.0);
}

void BM_ClassroomCircuits(benchmark::State& state) {
  static double one_bake_s = 0.0;
  const size_t circuits = static_cast<size_t>(state.range(0));
  const fs::path scene = fs::temp_directory_path() / ("radiosity-groups-bench-classroom-" + std::to_string(::getpid()) + ".glb");
  rad::scenes::writeClassroomCircuits(scene, std::vector<double>(std::max<size_t>(circuits, 1), 1.0));
  rad::BakeOptions options;
  for (size_t c = 0; c < circuits; ++c)
    options.light_groups.groups.push_back({"c" + std::to_string(c), {rad::scenes::classroomCircuit(c)}});
  bakeAndCount(state, scene, options, one_bake_s);
  fs::remove(scene);
}

void BM_BuildingCircuits(benchmark::State& state) {
  static double one_bake_s = 0.0;
  const int groups = static_cast<int>(state.range(0));
  rad::BakeOptions options;
  const std::vector<std::string> luminaires = luminaireNodes(buildingScene());
  std::map<std::string, size_t> room_index;  // "room f0 x1 z0" of "room f0 x1 z0 luminaire 1"
  for (int g = 0; g < groups; ++g) options.light_groups.groups.push_back({"g" + std::to_string(g), {}});
  for (const std::string& name : luminaires) {
    const std::string room = name.substr(0, name.find(" luminaire"));
    const size_t r = room_index.emplace(room, room_index.size()).first->second;
    if (groups > 0) options.light_groups.groups[r % static_cast<size_t>(groups)].members.push_back(name);
  }
  state.counters["luminaires"] = static_cast<double>(luminaires.size());
  bakeAndCount(state, buildingScene(), options, one_bake_s);
}

BENCHMARK(BM_ClassroomCircuits)->ArgName("groups")->Arg(0)->Arg(1)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_BuildingCircuits)->ArgName("groups")->Arg(0)->Arg(1)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
