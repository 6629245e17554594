#include "engine/output/false_colour.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace rad {

// The same numbers as RED, GREEN, BLUE in viewer/false_colour.js (FalseColour.MatchesViewer).
const std::array<std::array<double, 6>, 3> kTurboCoefficients = {{
    {0.13572138, 4.61539260, -42.66032258, 132.13108234, -152.94239396, 59.28637943},
    {0.09140261, 2.19418839, 4.84296658, -14.18503333, 4.27729857, 2.82956604},
    {0.10667330, 12.64194608, -60.58204836, 110.36276771, -89.90310912, 27.34824973},
}};

namespace {

uint8_t toByte(double unit) { return static_cast<uint8_t>(std::lround(std::clamp(unit, 0.0, 1.0) * 255.0)); }

constexpr int kInverseSteps = 4096;

std::vector<Rgb8> rampTable() {
  std::vector<Rgb8> table(kInverseSteps + 1);
  for (int k = 0; k <= kInverseSteps; ++k) table[k] = rampColour(double(k) / kInverseSteps);
  return table;
}

std::string trimmed(double v, int precision) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.*g", precision, v);
  return text;
}

}  // namespace

std::array<double, 3> turbo(double t) {
  const double x = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
  std::array<double, 3> out{};
  for (int k = 0; k < 3; ++k) {
    const auto& c = kTurboCoefficients[k];
    out[k] = std::clamp(c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * (c[4] + x * c[5])))), 0.0, 1.0);
  }
  return out;
}

Rgb8 rampColour(double t) {
  const auto c = turbo(t);
  return {toByte(c[0]), toByte(c[1]), toByte(c[2])};
}

double scalePosition(double lux, const LuxScale& s) {
  if (!std::isfinite(lux)) lux = 0.0;
  const double p = s.log ? std::log(std::max(lux, 1e-30) / s.min) / std::log(s.max / s.min)
                         : (lux - s.min) / (s.max - s.min);
  return std::isfinite(p) ? std::clamp(p, 0.0, 1.0) : 0.0;
}

double luxAt(double position, const LuxScale& s) {
  return s.log ? s.min * std::pow(s.max / s.min, position) : s.min + position * (s.max - s.min);
}

Rgb8 falseColour(double lux, const LuxScale& scale) { return rampColour(scalePosition(lux, scale)); }

double rampPositionOf(Rgb8 colour) {
  static const std::vector<Rgb8> table = rampTable();
  int best = 0;
  long best_d = std::numeric_limits<long>::max();
  for (int k = 0; k <= kInverseSteps; ++k) {
    const long dr = long(table[k].r) - colour.r, dg = long(table[k].g) - colour.g, db = long(table[k].b) - colour.b;
    const long d = dr * dr + dg * dg + db * db;
    if (d < best_d) best_d = d, best = k;
  }
  // Where several steps share a colour, the middle of that run.
  int last = best;
  while (last < kInverseSteps && table[last + 1] == table[best]) ++last;
  return 0.5 * (best + last) / kInverseSteps;
}

LuxScales luxScales(std::span<const float> lux) {
  std::vector<float> lit;
  for (const float y : lux)
    if (y > 0.0f && std::isfinite(y)) lit.push_back(y);
  if (lit.empty()) return {{0.0, 1.0, false}, {0.001, 1.0, true}};
  std::sort(lit.begin(), lit.end());
  const auto at = [&](double q) { return double(lit[std::min(lit.size() - 1, size_t(q * double(lit.size())))]); };
  const double max = at(0.995);
  const double low = at(0.01) < max ? std::max(at(0.01), max / 1000.0) : max / 1000.0;
  return {{0.0, max, false}, {low, max, true}};
}

std::vector<double> legendTicks(const LuxScale& s) {
  std::vector<double> out;
  if (!(s.max > s.min)) return out;
  if (s.log) {
    const double decades = std::log10(s.max / s.min);
    const std::vector<double> steps = decades < 2.5 ? std::vector<double>{1, 2, 5} : std::vector<double>{1};
    for (int e = int(std::floor(std::log10(s.min))); e <= int(std::ceil(std::log10(s.max))); ++e)
      for (const double m : steps) out.push_back(m * std::pow(10.0, e));
  } else {
    const double raw = (s.max - s.min) / 5.0;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    double step = 10.0 * p;
    for (const double m : {1.0, 2.0, 5.0})
      if (m * p >= raw) {
        step = m * p;
        break;
      }
    for (double v = std::ceil(s.min / step) * step; v <= s.max * (1 + 1e-9); v += step) out.push_back(v);
  }
  std::erase_if(out, [&](double v) { return v < s.min * (1 - 1e-9) || v > s.max * (1 + 1e-9); });
  return out;
}

std::string formatLux(double v) {
  if (v >= 100.0) return trimmed(std::round(v), 12);
  if (v >= 1.0) return trimmed(v, 2);
  return trimmed(v, 1);
}

int legendHeight() { return kLegendBarTop + kLegendBarHeight + 6 + 2 * kGlyphHeight + 6 + 2 * kGlyphHeight + 8; }

RgbImage legendImage(int width, const LuxScale& scale) {
  RgbImage img(width, legendHeight());
  const int bar = width - 2 * kLegendMargin;
  const Rgb8 ink{0, 0, 0};
  for (int x = 0; x < bar; ++x)
    img.fillRect(kLegendMargin + x, kLegendBarTop, kLegendMargin + x + 1, kLegendBarTop + kLegendBarHeight,
                 rampColour(double(x) / (bar - 1)));
  const int tick_bottom = kLegendBarTop + kLegendBarHeight + 4;
  int free_from = 0;  // labels that would overlap the previous one are left out
  for (const double v : legendTicks(scale)) {
    const int x = kLegendMargin + int(std::lround(scalePosition(v, scale) * (bar - 1)));
    img.fillRect(x, kLegendBarTop + kLegendBarHeight, x + 1, tick_bottom, ink);
    const std::string label = formatLux(v);
    const int w = textWidth(label, 2);
    const int left = std::clamp(x - w / 2, 0, width - w);
    if (left < free_from) continue;
    img.text(left, tick_bottom + 2, label, ink, 2);
    free_from = left + w + 8;
  }
  const std::string title = scale.log ? "lux, log scale" : "lux, linear scale";
  img.text(kLegendMargin, tick_bottom + 2 + 2 * kGlyphHeight + 6, title, ink, 2);
  return img;
}

}  // namespace rad
