#pragma once
// Illuminance at a grid's points from the solution, through the point query the `illuminance`
// command answers with (engine/output/points_series.h): horizontal and vertical grids ask it on
// their normal; a cylindrical grid's value is the mean of the vertical illuminance over
// kCylinderDirections horizontal directions (for a point source at elevation angle e that mean is
// within −1.3% and +0.7% of the closed form I·cos e / (π r²), exact in the limit).
#include "engine/lighting/calc_grid.h"
#include "engine/mesh/solution.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/visibility/visibility.h"

#include <vector>

namespace rad {

constexpr int kCylinderDirections = 16;

// The unmaintained illuminance (lux) at each of the grid's points, row by row; 0 where a point
// is not inside.
std::vector<double> gridIlluminance(const CalcGrid& grid, const Scene& scene, const std::vector<Polygon>& polygons,
                                    const Visibility& vis, const Solution& solution);

}  // namespace rad
