#pragma once
// Points on a room's walls and ceiling where their illuminance is sampled (EN 12464-1 asks for
// the mean illuminance of both): the ceiling 1 cm below it over every few floor cells, facing
// down; the walls 1 cm in front of them where the room's cells meet them, at a sixth, half and
// five sixths of the storey's height, facing into the room.
#include "engine/lighting/rooms.h"
#include "engine/output/points_csv.h"

#include <vector>

namespace rad {

// At most about `max_points` each, spread evenly over the surface. Each is a full point query
// (tens of thousands of rays): 250 a room cost a 117-room building more than its solve (463 s
// of CPU against 166 s), and the mean of a smooth field needs far fewer.
std::vector<IlluminancePoint> ceilingPoints(const Room& room, size_t max_points = 30);
std::vector<IlluminancePoint> wallPoints(const Room& room, size_t max_points = 30);

}  // namespace rad
