#pragma once
// EN 12464-1's calculation grid: the largest spacing p = 0.2 × 5^log10(d) for an area whose
// longer side is d (metres), at most 10 m, and the cell counts that keep each cell's sides
// within it and within 1:2 of each other.
#include <optional>

namespace rad {

constexpr double kMaxGridSpacing_m = 10.0;

// p(d) = 0.2 × 5^log10(d), capped at 10 m; d ≤ 0 gives the spacing of a 1 cm side.
double en12464Spacing(double longer_side_m);

// Cells along the two sides of a rectangle and their sizes: sides / counts.
struct GridCells {
  int nu = 1, nv = 1;
  double pu = 0.0, pv = 0.0;
};

// At most `spacing_u`/`spacing_v` (EN 12464-1's p of the longer side when unset) along each
// side, and more cells along a side until each cell's aspect lies within 0.5 to 2.
GridCells gridCells(double length_u, double length_v, std::optional<double> spacing_u = std::nullopt,
                    std::optional<double> spacing_v = std::nullopt);

}  // namespace rad
