#pragma once
// A grid's points as CSV: x,y,z,lux (maintained) and, with a daylight factor, df_percent; one
// row per point computed, row by row.
#include "engine/lighting/calc_grid.h"

#include <filesystem>
#include <vector>

namespace rad {

// Throws std::runtime_error when the file cannot be written. `df_percent` empty: no column.
void writeGridCsv(const std::filesystem::path& path, const CalcGrid& grid, const std::vector<double>& lux,
                  const std::vector<double>& df_percent);

}  // namespace rad
