#pragma once
// grids/<name>.png: a calculation grid of report.json's `lighting.grids` as a plan. The lux is
// interpolated bilinearly between the points in false colour (a linear scale from 0 to a round
// lux above the grid's largest value), isolux lines at the legend's ticks (marching squares over
// the points) carry their lux, the room's outline is drawn where the room has one, and the legend
// sits below. Point (i, j) of a grid lies at origin + (i + ½)·spacing_u·u + (j + ½)·spacing_v·v,
// the centre of its cell; u runs to the right, v down the picture. Points left out are null.
#include "engine/output/false_colour.h"

#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace rad {

struct GridValues {
  std::string name;
  int nu = 0, nv = 0;
  double pu = 1.0, pv = 1.0;          // spacing, m
  std::array<double, 3> origin{}, u{1, 0, 0}, v{0, 0, 1};
  std::vector<double> lux;            // nv rows of nu values
  std::vector<std::array<double, 3>> outline;  // the room's, when report.json has one
};

// The grid as report.json has it, with `outline` from `lighting.rooms[]` of its room when that
// room has one and the grid is horizontal. Throws std::runtime_error naming the grid when `lux` is not nu × nv numbers.
GridValues gridValues(const nlohmann::json& grid, const nlohmann::json& lighting);

// One isolux segment in point-lattice coordinates (i along u, j along v).
struct IsoSegment {
  double i0, j0, i1, j1;
};
// Marching squares at `level` over the nu × nv values (a saddle decided by its centre's mean).
std::vector<IsoSegment> isoluxSegments(const GridValues& grid, double level);

// The scale a plan uses: linear, 0 to the smallest 1-2-5 step at or above the largest value.
LuxScale planScale(const GridValues& grid);

struct GridPlan {
  RgbImage image;
  LuxScale scale;
  // Where point (i, j) is drawn: x = x0 + (i + 0.5) × cell_u_px, y = y0 + (j + 0.5) × cell_v_px.
  double x0 = 0, y0 = 0, cell_u_px = 0, cell_v_px = 0;
  int legend_top = 0;
};
GridPlan drawGridPlan(const GridValues& grid);

}  // namespace rad
