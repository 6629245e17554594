#include "engine/lighting/grid_spacing.h"

#include <algorithm>
#include <cmath>

namespace rad {
namespace {

constexpr double kMinSide_m = 0.01;
// A side a whole number of spacings long is not given one more cell by rounding.
constexpr double kCountSlack = 1e-9;

int cellsAlong(double length, double spacing) {
  return std::max(1, static_cast<int>(std::ceil(length / spacing - kCountSlack)));
}

}  // namespace

double en12464Spacing(double longer_side_m) {
  const double d = std::max(longer_side_m, kMinSide_m);
  return std::min(kMaxGridSpacing_m, 0.2 * std::pow(5.0, std::log10(d)));
}

GridCells gridCells(double length_u, double length_v, std::optional<double> spacing_u,
                    std::optional<double> spacing_v) {
  length_u = std::max(length_u, kMinSide_m);
  length_v = std::max(length_v, kMinSide_m);
  const double p = en12464Spacing(std::max(length_u, length_v));
  GridCells c;
  c.nu = cellsAlong(length_u, spacing_u.value_or(p));
  c.nv = cellsAlong(length_v, spacing_v.value_or(p));
  // A side shorter than the spacing makes thin cells: the other side's cells shrink to match.
  while (length_u / c.nu > 2.0 * (length_v / c.nv)) ++c.nu;
  while (length_v / c.nv > 2.0 * (length_u / c.nu)) ++c.nv;
  c.pu = length_u / c.nu;
  c.pv = length_v / c.nv;
  return c;
}

}  // namespace rad
