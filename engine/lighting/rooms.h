#pragma once
// Rooms found from the geometry, for the automatic work-plane grids and the rooms' wall and
// ceiling figures. Up is glTF's +Y. On a raster of square cells over the plan:
//  - a floor is an upward-facing horizontal surface with no other upward-facing one less than
//    2 m below it (furniture stands on floors) and a downward-facing one at least 2 m above it
//    (a ceiling, a storey);
//  - a wall of that floor is a vertical polygon reaching from at most 2.2 m above it (door
//    lintels count) to at least 2 m above it (furniture is lower);
//  - a room is a set of floor cells at one level connected side to side without crossing a
//    wall, of 1 m² or more; floors under a glTF node whose extras.radiosity.room names a room
//    are that room, connected or not.
// An opening as high as the ceiling (an arch without a lintel) joins the rooms either side.
#include "engine/core/types.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"

#include <optional>
#include <string>
#include <vector>

namespace rad {

// Where a room's floor cell meets a wall: a point 1 cm in front of the wall, at floor height,
// the unit horizontal normal towards the room, and the ceiling's height there.
struct WallSpot {
  Vec3 point{0.0};
  Vec3 inward{0.0};
  double ceiling_y = 0.0;
};

struct Room {
  std::string name;
  bool named = false;  // by glTF extras
  double floor_y = 0.0;
  double floor_area_m2 = 0.0;
  // The room's cells on the plan: nz rows of nx, cell (i, k) centred at
  // (x0 + (i + ½)·cell, z0 + (k + ½)·cell); mask 1 where the room is, with its ceiling's height.
  double cell = 0.1, x0 = 0.0, z0 = 0.0;
  int nx = 0, nz = 0;
  std::vector<char> mask;
  std::vector<double> ceiling_y;
  std::vector<WallSpot> walls;

  bool contains(double x, double z) const;
  // Every cell centre less than `radius` from (x, z) is the room's (the wall band test).
  bool containsDisc(double x, double z, double radius) const;
};

struct RoomOptions {
  double cell_m = 0.1;          // the raster's cell (larger where the plan would need more cells)
  size_t max_cells = 4'000'000;
  double min_area_m2 = 1.0;
};

std::vector<Room> findRooms(const Scene& scene, const std::vector<Polygon>& polygons, const RoomOptions& options = {});

// The room whose floor lies under `x` within a storey's height (3.5 m at most); none when no room does.
const Room* roomAt(const std::vector<Room>& rooms, const Vec3& x);

}  // namespace rad
