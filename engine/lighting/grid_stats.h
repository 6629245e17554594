#pragma once
// EN 12464-1's figures of a grid's illuminance: mean, minimum, maximum, the uniformity
// U0 = Emin / Ē and Emin / Emax, over the points computed.
#include <cstddef>
#include <span>

namespace rad {

struct GridStats {
  double mean = 0.0, min = 0.0, max = 0.0;
  double u0 = 0.0;         // Emin / Ē; 0 when Ē is 0
  double min_over_max = 0.0;  // Emin / Emax; 0 when Emax is 0
  size_t points = 0;
};

// Over `values` where `inside` (same length) is nonzero; all zero when no point is inside.
GridStats gridStats(std::span<const double> values, std::span<const char> inside);

}  // namespace rad
