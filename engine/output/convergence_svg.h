#pragma once
// convergence.svg: residual (unshot fraction) against wall time, log-scale residual axis.
#include <filesystem>
#include <string>
#include <vector>

namespace rad {

struct ConvergenceSample {
  double t_s = 0.0;
  double residual = 1.0;  // unshot fraction of the injected power
};

// Non-finite samples are skipped; residuals at or below zero are clamped to the plot's floor
// (1e-12). Always yields a complete SVG document, also for an empty series.
std::string convergenceSvg(const std::vector<ConvergenceSample>& series);

// Several named series on one log-scale plot, with a legend: the error-against-time comparison
// of configurations (tests/bench/error_vs_time). `y_label` names the quantity plotted.
struct NamedSeries {
  std::string name;
  std::vector<ConvergenceSample> samples;
};
std::string convergenceSvg(const std::vector<NamedSeries>& series, const std::string& title,
                           const std::string& y_label);

// Throws std::runtime_error naming the file when it cannot be written.
void writeConvergenceSvg(const std::vector<ConvergenceSample>& series,
                         const std::filesystem::path& path);

}  // namespace rad
