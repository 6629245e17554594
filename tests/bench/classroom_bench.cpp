// The classroom (Shirley's ERW5 test scene 8) baked with the default options, then with each
// link policy and with the gathering solver: prints wall time, polygon, element and link
// counts, rays cast and peak RSS (the process's: a later run's peak includes the earlier ones'
// unless run alone with --benchmark_filter). Target: under 30 s on the 2-core development
// machine for the default. Also the lightmap stage's CPU time against the solve's (target: at most
// half), and choice 4, the element texels, for the stage's cost without the gathered texels.
// Numbers are printed, not asserted.
#include "engine/bake.h"

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <unistd.h>

namespace {

// The component choice a benchmark argument names: 0 shooting with top-level links (the
// default), 1 --links none, 2 --links all, 3 --solver gathering, 4 --lightmap-texels element.
rad::BakeOptions optionsFor(int64_t choice) {
  rad::BakeOptions o;
  if (choice == 1) o.links = rad::LinkPolicy::none;
  if (choice == 2) o.links = rad::LinkPolicy::all;
  if (choice == 3) o.solver = rad::SolverKind::gathering;
  if (choice == 4) o.lightmap_texels = rad::TexelMethod::element;
  return o;
}

void BM_ClassroomBake(benchmark::State& state) {
  const std::filesystem::path scene = std::filesystem::path(RADIOSITY_TEST_DATA) / "scenes/classroom.glb";
  const auto out = std::filesystem::temp_directory_path() / ("radiosity-bench-" + std::to_string(::getpid()));
  rad::BakeSummary summary;
  for (auto _ : state) {
    summary = rad::bake(scene, out, optionsFor(state.range(0)));
    benchmark::DoNotOptimize(summary);
  }
  // CPU seconds per phase, from report.json: the lightmap stage against the solve.
  std::map<std::string, double> cpu;
  for (const auto& phase : nlohmann::json::parse(std::ifstream(out / "report.json"))["timings"])
    cpu[phase["phase"].get<std::string>()] = phase["cpu_s"].get<double>();
  std::filesystem::remove_all(out);
  state.counters["solve_cpu_s"] = cpu["solve"];
  state.counters["lightmaps_cpu_s"] = cpu["lightmaps"];
  state.counters["preview_cpu_s"] = cpu["preview"];
  state.counters["lightmaps_per_solve"] = cpu["solve"] > 0.0 ? cpu["lightmaps"] / cpu["solve"] : 0.0;
  state.counters["input_triangles"] = static_cast<double>(summary.input_triangles);
  state.counters["polygons"] = static_cast<double>(summary.polygons);
  state.counters["elements"] = static_cast<double>(summary.elements);
  state.counters["top_level_links"] = static_cast<double>(summary.top_level_links);
  state.counters["stored_links"] = static_cast<double>(summary.stored_links);
  state.counters["stored_link_MiB"] = static_cast<double>(summary.stored_link_bytes) / (1024.0 * 1024.0);
  state.counters["iterations"] = static_cast<double>(summary.iterations);
  state.counters["rays_cast"] = static_cast<double>(summary.rays_cast);
  state.counters["unshot_fraction"] = summary.unshot_fraction;
  state.counters["residual_estimate"] = summary.residual_estimate;
  state.counters["peak_rss_MiB"] = static_cast<double>(summary.peak_rss_bytes) / (1024.0 * 1024.0);
  state.counters["wall_s"] = summary.wall_s;
}

BENCHMARK(BM_ClassroomBake)->ArgName("choice")->DenseRange(0, 4)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
