#pragma once
// Calculation points on the work plane of a room, as a lighting designer places them: a grid
// at a height above the floor, inside the floor's outline and away from the walls.
#include "engine/bake.h"
#include "engine/scene/polygon.h"

#include <filesystem>
#include <vector>

namespace rad::test {

// `count_s` × `count_t` points `height` metres above the largest upward-facing polygon (the
// floor; up is +Y, glTF's), over its frame inset by `margin` metres on every side, normals up.
// Throws std::runtime_error when the scene has no upward-facing polygon.
std::vector<IlluminancePoint> workPlanePoints(const std::vector<Polygon>& polygons, double height = 0.8,
                                              int count_s = 20, int count_t = 10, double margin = 0.5);

// The same for a glTF file (imported and merged as a bake does).
std::vector<IlluminancePoint> workPlanePoints(const std::filesystem::path& scene, double height = 0.8,
                                              int count_s = 20, int count_t = 10, double margin = 0.5);

// The last column (lux) of a bake's illuminance.csv, row by row after the header.
std::vector<double> readLuxColumn(const std::filesystem::path& illuminance_csv);

}  // namespace rad::test
