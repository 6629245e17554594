// The classroom (Shirley's ERW5 test scene 8) baked with the default options, then with each
// link policy and with the gathering solver: prints wall time, polygon, element and link
// counts, rays cast and peak RSS (the process's: a later run's peak includes the earlier ones'
// unless run alone with --benchmark_filter). Target: under 30 s on the 2-core development
// machine for the default. Numbers are printed, not asserted.
#include "engine/bake.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <unistd.h>

namespace {

// The component choice a benchmark argument names: 0 shooting with top-level links (the
// default), 1 --links none, 2 --links all, 3 --solver gathering.
rad::BakeOptions optionsFor(int64_t choice) {
  rad::BakeOptions o;
  if (choice == 1) o.links = rad::LinkPolicy::none;
  if (choice == 2) o.links = rad::LinkPolicy::all;
  if (choice == 3) o.solver = rad::SolverKind::gathering;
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
  std::filesystem::remove_all(out);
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

BENCHMARK(BM_ClassroomBake)->ArgName("choice")->DenseRange(0, 3)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
