// The classroom (Shirley's ERW5 test scene 8) baked with the default options: prints wall
// time, polygon, element and top-level-link counts, rays cast and peak RSS. Target: under
// 30 s on the 2-core development machine. Numbers are printed, not asserted.
#include "engine/bake.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <unistd.h>

namespace {

void BM_ClassroomBake(benchmark::State& state) {
  const std::filesystem::path scene = std::filesystem::path(RADIOSITY_SHARED_DATA) / "scenes/classroom.glb";
  const auto out = std::filesystem::temp_directory_path() / ("radiosity-bench-" + std::to_string(::getpid()));
  rad::BakeSummary summary;
  for (auto _ : state) {
    summary = rad::bake(scene, out, rad::BakeOptions{});
    benchmark::DoNotOptimize(summary);
  }
  std::filesystem::remove_all(out);
  state.counters["input_triangles"] = static_cast<double>(summary.input_triangles);
  state.counters["polygons"] = static_cast<double>(summary.polygons);
  state.counters["elements"] = static_cast<double>(summary.elements);
  state.counters["top_level_links"] = static_cast<double>(summary.top_level_links);
  state.counters["rays_cast"] = static_cast<double>(summary.rays_cast);
  state.counters["unshot_fraction"] = summary.unshot_fraction;
  state.counters["residual_estimate"] = summary.residual_estimate;
  state.counters["peak_rss_MiB"] = static_cast<double>(summary.peak_rss_bytes) / (1024.0 * 1024.0);
  state.counters["wall_s"] = summary.wall_s;
}

BENCHMARK(BM_ClassroomBake)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
