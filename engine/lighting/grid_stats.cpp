#include "engine/lighting/grid_stats.h"

#include <algorithm>
#include <limits>

namespace rad {

GridStats gridStats(std::span<const double> values, std::span<const char> inside) {
  GridStats s;
  double sum = 0.0;
  s.min = std::numeric_limits<double>::infinity();
  s.max = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < values.size() && i < inside.size(); ++i) {
    if (!inside[i]) continue;
    sum += values[i];
    s.min = std::min(s.min, values[i]);
    s.max = std::max(s.max, values[i]);
    ++s.points;
  }
  if (s.points == 0) return GridStats{};
  s.mean = sum / static_cast<double>(s.points);
  s.u0 = s.mean > 0.0 ? s.min / s.mean : 0.0;
  s.min_over_max = s.max > 0.0 ? s.min / s.max : 0.0;
  return s;
}

}  // namespace rad
