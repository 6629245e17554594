#pragma once
// What the lighting results (calculation grids, their statistics, the daylight factor) are asked
// for: the job spec's "maintenance_factor", "automatic_grids" and "grids" (jobs/grid_spec.cpp
// reads them; docs/job-spec.md is the reference).
#include "engine/core/types.h"

#include <optional>
#include <string>
#include <vector>

namespace rad {

// What a grid's points measure: illuminance on a horizontal plane facing up, on a vertical plane
// facing the grid's normal, or the cylindrical illuminance of a small vertical cylinder.
enum class GridKind { horizontal, vertical, cylindrical };

// A grid the user lays out: a rectangle origin + a·u + b·v (a, b in [0, 1]) whose points sit at
// the centres of its cells. Horizontal and cylindrical grids lie in a horizontal plane; a
// vertical grid's plane is vertical and faces u × v.
struct UserGrid {
  std::string name;
  GridKind kind = GridKind::horizontal;
  Vec3 origin{0.0};
  Vec3 u{1.0, 0.0, 0.0};
  Vec3 v{0.0, 0.0, 1.0};
  std::optional<double> spacing_u, spacing_v;  // metres; unset: EN 12464-1's rule
  bool task_area = false;     // also report its surrounding band as a grid of its own
  double surrounding_m = 0.5;  // that band's width
  std::optional<std::string> room;
  std::string source = "spec";  // "spec" or "gltf"
};

struct LightingOptions {
  // Maintained illuminance = computed × this (EN 12464-1's MF for the installation's ageing and
  // soiling); the daylight factor is a ratio and is not scaled.
  double maintenance_factor = 0.8;
  bool automatic_grids = true;      // a work-plane grid over each room found
  double work_plane_height_m = 0.8;  // above the room's floor
  double wall_band_m = 0.5;          // left out along the walls
  std::vector<UserGrid> grids;
};

}  // namespace rad
