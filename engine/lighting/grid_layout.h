#pragma once
// The grids a bake computes: a work plane over each room found (EN 12464-1's spacing, its wall
// band left out), the user's grids, and each task area's surrounding band.
#include "engine/lighting/calc_grid.h"
#include "engine/lighting/lighting_options.h"
#include "engine/lighting/rooms.h"

#include <vector>

namespace rad {

// The work plane `height` above the room's floor over its plan less `band` along its edges:
// the rectangle around what is left, its points where the room is at least `band` around them.
// None when nothing is left.
std::optional<CalcGrid> workPlaneGrid(const Room& room, double height, double band);

// A user grid as laid out (horizontal and cylindrical: the normal up; vertical: u × v).
CalcGrid userGrid(const UserGrid& spec, const std::vector<Room>& rooms);

// A task area's surrounding band: the task's rectangle grown by `band` on every side, the task
// area itself left out.
CalcGrid surroundingGrid(const CalcGrid& task, const UserGrid& spec);

}  // namespace rad
