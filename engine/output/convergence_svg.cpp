#include "engine/output/convergence_svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rad {
namespace {

constexpr double kWidth = 640, kHeight = 400;
constexpr double kLeft = 80, kRight = 24, kTop = 24, kBottom = 56;
constexpr double kResidualFloor = 1e-12;

struct Plot {
  double t_max = 1.0;
  int decade_lo = -3, decade_hi = 0;  // log10 range of the y axis

  double x(double t) const { return kLeft + (kWidth - kLeft - kRight) * t / t_max; }
  double y(double residual) const {
    const double l = std::log10(std::max(residual, kResidualFloor));
    const double f = (l - decade_lo) / double(decade_hi - decade_lo);
    return kTop + (kHeight - kTop - kBottom) * (1.0 - f);
  }
};

std::vector<ConvergenceSample> cleanSeries(const std::vector<ConvergenceSample>& series) {
  std::vector<ConvergenceSample> out;
  for (const ConvergenceSample& s : series)
    if (std::isfinite(s.t_s) && std::isfinite(s.residual))
      out.push_back({std::max(s.t_s, 0.0), std::max(s.residual, kResidualFloor)});
  return out;
}

Plot fitPlot(const std::vector<ConvergenceSample>& samples) {
  Plot plot;
  if (samples.empty()) return plot;
  double t_max = 0.0, r_min = samples[0].residual, r_max = samples[0].residual;
  for (const ConvergenceSample& s : samples) {
    t_max = std::max(t_max, s.t_s);
    r_min = std::min(r_min, s.residual);
    r_max = std::max(r_max, s.residual);
  }
  plot.t_max = t_max > 0.0 ? t_max : 1.0;
  plot.decade_lo = static_cast<int>(std::floor(std::log10(r_min)));
  plot.decade_hi = static_cast<int>(std::ceil(std::log10(r_max)));
  if (plot.decade_hi <= plot.decade_lo) plot.decade_hi = plot.decade_lo + 1;
  return plot;
}

// A "nice" tick step (1, 2 or 5 × 10^k) giving about five ticks over [0, range].
double niceStep(double range) {
  const double raw = range / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * mag;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  return buf;
}

std::string tickLabel(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

void writeAxes(std::ostream& o, const Plot& p, const std::string& y_label) {
  const double x0 = kLeft, x1 = kWidth - kRight, y0 = kHeight - kBottom, y1 = kTop;
  o << "<rect x=\"" << num(x0) << "\" y=\"" << num(y1) << "\" width=\"" << num(x1 - x0)
    << "\" height=\"" << num(y0 - y1) << "\" fill=\"none\" stroke=\"#333\"/>\n";
  const int span = p.decade_hi - p.decade_lo;
  const int every = std::max(1, (span + 9) / 10);  // at most about ten labelled decades
  for (int k = p.decade_lo; k <= p.decade_hi; k += every) {
    const double y = p.y(std::pow(10.0, k));
    o << "<line class=\"ytick\" x1=\"" << num(x0 - 5) << "\" y1=\"" << num(y) << "\" x2=\""
      << num(x1) << "\" y2=\"" << num(y) << "\" stroke=\"#ddd\"/>\n"
      << "<text class=\"ylabel\" x=\"" << num(x0 - 8) << "\" y=\"" << num(y + 4)
      << "\" text-anchor=\"end\">1e" << k << "</text>\n";
  }
  const double step = niceStep(p.t_max);
  for (int i = 0; i * step <= p.t_max * (1 + 1e-9); ++i) {
    const double x = p.x(i * step);
    o << "<line class=\"xtick\" x1=\"" << num(x) << "\" y1=\"" << num(y0) << "\" x2=\"" << num(x)
      << "\" y2=\"" << num(y0 + 5) << "\" stroke=\"#333\"/>\n"
      << "<text class=\"xlabel\" x=\"" << num(x) << "\" y=\"" << num(y0 + 20)
      << "\" text-anchor=\"middle\">" << tickLabel(i * step) << "</text>\n";
  }
  o << "<text x=\"" << num((x0 + x1) / 2) << "\" y=\"" << num(kHeight - 12)
    << "\" text-anchor=\"middle\">time (s)</text>\n"
    << "<text x=\"18\" y=\"" << num((y0 + y1) / 2) << "\" text-anchor=\"middle\" transform=\"rotate(-90 18 "
    << num((y0 + y1) / 2) << ")\">" << y_label << "</text>\n";
}

// The Tableau-10 colours, one per series.
constexpr const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

std::string escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

}  // namespace

std::string convergenceSvg(const std::vector<NamedSeries>& series, const std::string& title,
                           const std::string& y_label) {
  std::vector<std::vector<ConvergenceSample>> cleaned;
  std::vector<ConvergenceSample> all;
  for (const NamedSeries& s : series) {
    cleaned.push_back(cleanSeries(s.samples));
    all.insert(all.end(), cleaned.back().begin(), cleaned.back().end());
  }
  const Plot plot = fitPlot(all);
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"" << kHeight
    << "\" viewBox=\"0 0 " << kWidth << ' ' << kHeight
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<title>" << escaped(title) << "</title>\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  writeAxes(o, plot, escaped(y_label));
  if (all.empty()) {
    o << "<text x=\"" << num(kWidth / 2) << "\" y=\"" << num(kHeight / 2)
      << "\" text-anchor=\"middle\">no data</text>\n";
  }
  for (size_t k = 0; k < cleaned.size(); ++k) {
    const auto& samples = cleaned[k];
    const char* colour = kPalette[k % std::size(kPalette)];
    if (samples.empty()) continue;
    o << "<polyline class=\"residual\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\" points=\"";
    for (size_t i = 0; i < samples.size(); ++i)
      o << (i ? " " : "") << num(plot.x(samples[i].t_s)) << ',' << num(plot.y(samples[i].residual));
    o << "\"/>\n";
    const ConvergenceSample& last = samples.back();
    o << "<circle cx=\"" << num(plot.x(last.t_s)) << "\" cy=\"" << num(plot.y(last.residual))
      << "\" r=\"3\" fill=\"" << colour << "\"/>\n";
  }
  // The legend, top right, only where there is more than one series to tell apart.
  if (series.size() > 1)
    for (size_t k = 0; k < series.size(); ++k) {
      const double y = kTop + 16 + 16 * static_cast<double>(k);
      const double x = kWidth - kRight - 200;
      o << "<line x1=\"" << num(x) << "\" y1=\"" << num(y - 4) << "\" x2=\"" << num(x + 20) << "\" y2=\"" << num(y - 4)
        << "\" stroke=\"" << kPalette[k % std::size(kPalette)] << "\" stroke-width=\"2\"/>\n"
        << "<text class=\"legend\" x=\"" << num(x + 26) << "\" y=\"" << num(y) << "\">" << escaped(series[k].name)
        << "</text>\n";
    }
  o << "</svg>\n";
  return o.str();
}

std::string convergenceSvg(const std::vector<ConvergenceSample>& series) {
  return convergenceSvg({NamedSeries{"residual", series}}, "Convergence: residual against time",
                        "residual (unshot fraction)");
}

void writeConvergenceSvg(const std::vector<ConvergenceSample>& series,
                         const std::filesystem::path& path) {
  std::ofstream file(path, std::ios::binary);
  file << convergenceSvg(series);
  if (!file) throw std::runtime_error(path.string() + ": cannot write the convergence plot");
}

}  // namespace rad
