#pragma once
// False colour: lux through Google's Turbo ramp (Mikhailov 2019, its published polynomial fit),
// on a linear or a logarithmic scale, and the legend that draws the same ramp with its lux.
// Turbo rather than Radiance's `falsecolor` palette: it is the one the viewer already shows
// (viewer/false_colour.js holds the same coefficients, a unit test compares them), its
// lightness rises and falls smoothly without viridis's dark, hard-to-tell low end, and its
// colours are distinct along its length, so a colour reads back to one lux value.
#include "engine/output/raster.h"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rad {

// The ramp's polynomial coefficients, c0 + c1 t + ... + c5 t^5 per sRGB channel.
extern const std::array<std::array<double, 6>, 3> kTurboCoefficients;

// sRGB-encoded components in [0, 1] for a ramp position t (clamped to [0, 1]).
std::array<double, 3> turbo(double t);
Rgb8 rampColour(double t);

struct LuxScale {
  double min = 0.0, max = 1.0;
  bool log = false;
};

// Where `lux` falls on the scale, 0 to 1, and back (viewer/false_colour.js computes the same).
double scalePosition(double lux, const LuxScale& scale);
double luxAt(double position, const LuxScale& scale);
Rgb8 falseColour(double lux, const LuxScale& scale);

// The ramp position whose colour is nearest `colour` (a 4096-step table of the ramp, least
// squares in sRGB bytes): the inverse of rampColour within one byte step.
double rampPositionOf(Rgb8 colour);

// The viewer's scales for a set of lux values: linear from 0 to the 99.5th percentile of the
// positive ones (a bright spot under a lamp would squeeze the rest); log over three decades below
// it, or down to the 1st percentile when that is higher.
struct LuxScales {
  LuxScale linear, log;
};
LuxScales luxScales(std::span<const float> lux);

// Legend ticks: 1-2-5 steps on a linear scale (about five), powers of ten (and their 2 and 5
// multiples over fewer than 2.5 decades) on a log one; all within the scale.
std::vector<double> legendTicks(const LuxScale& scale);
std::string formatLux(double lux);

// The legend band, `width` pixels wide: the ramp as a bar (column x at ramp position
// (x - kLegendMargin) / (bar width - 1)), tick marks, their lux labels and the scale's name.
constexpr int kLegendMargin = 24;
constexpr int kLegendBarTop = 8;
constexpr int kLegendBarHeight = 18;
int legendHeight();
RgbImage legendImage(int width, const LuxScale& scale);

}  // namespace rad
