// The classroom baked with its ceiling lights (emissive material mgf_5) given the measured
// incandescent spectrum, in each representation: rgb, four samples and 81 bands. Prints wall
// time, solves and peak RSS; numbers are printed, not asserted. Peak RSS is the process's, so
// run one representation per process for its own figure:
//   classroom_spectral_bench --benchmark_filter=BM_ClassroomSpectral/0/   (rgb; /1/ four_sample, /2/ bands)
// A coarse residual (0.05) keeps the three within minutes on the 2-core machine.
#include "engine/bake.h"
#include "engine/core/memory.h"

#include <benchmark/benchmark.h>

#include <filesystem>
#include <unistd.h>

namespace {

constexpr rad::SpectralChoice kChoices[] = {rad::SpectralChoice::rgb, rad::SpectralChoice::four_sample,
                                            rad::SpectralChoice::bands};

void BM_ClassroomSpectral(benchmark::State& state) {
  const std::filesystem::path data(RADIOSITY_TEST_DATA);
  const auto out = std::filesystem::temp_directory_path() / ("radiosity-spectral-bench-" + std::to_string(::getpid()));
  rad::BakeOptions options;
  options.residual = 0.05;
  options.spectral = kChoices[state.range(0)];
  options.spectra = {{rad::SpectrumAssignment::Target::light, "mgf_5", data / "spectra/lamp_incandescent.csv", ""}};
  rad::BakeSummary summary;
  for (auto _ : state) {
    summary = rad::bake(data / "scenes/classroom.glb", out, options);
    benchmark::DoNotOptimize(summary);
  }
  std::filesystem::remove_all(out);
  state.SetLabel(state.range(0) == 0 ? "rgb" : state.range(0) == 1 ? "four_sample" : "bands81");
  state.counters["elements"] = static_cast<double>(summary.elements);
  state.counters["rays_cast"] = static_cast<double>(summary.rays_cast);
  state.counters["unshot_fraction"] = summary.unshot_fraction;
  state.counters["peak_rss_MiB"] = static_cast<double>(summary.peak_rss_bytes) / (1024.0 * 1024.0);
  state.counters["wall_s"] = summary.wall_s;
}

BENCHMARK(BM_ClassroomSpectral)->DenseRange(0, 2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
