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

// Throws std::runtime_error naming the file when it cannot be written.
void writeConvergenceSvg(const std::vector<ConvergenceSample>& series,
                         const std::filesystem::path& path);

}  // namespace rad
