#include "engine/lighting/room_surfaces.h"

#include <cmath>

namespace rad {
namespace {

constexpr double kOffset_m = 0.01;
constexpr double kWallHeights[] = {1.0 / 6.0, 0.5, 5.0 / 6.0};

size_t strideFor(size_t count, size_t max_points) {
  return count <= max_points ? 1 : (count + max_points - 1) / max_points;
}

}  // namespace

std::vector<IlluminancePoint> ceilingPoints(const Room& room, size_t max_points) {
  size_t cells = 0;
  for (const char m : room.mask) cells += m != 0;
  // A square stride over the plan keeps the points spread in both directions.
  const int stride = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(strideFor(cells, max_points)))));
  std::vector<IlluminancePoint> out;
  for (int k = stride / 2; k < room.nz; k += stride)
    for (int i = stride / 2; i < room.nx; i += stride) {
      const size_t at = static_cast<size_t>(k) * static_cast<size_t>(room.nx) + static_cast<size_t>(i);
      if (!room.mask[at]) continue;
      out.push_back({Vec3(room.x0 + (i + 0.5) * room.cell, room.ceiling_y[at] - kOffset_m, room.z0 + (k + 0.5) * room.cell),
                     Vec3(0.0, -1.0, 0.0)});
    }
  return out;
}

std::vector<IlluminancePoint> wallPoints(const Room& room, size_t max_points) {
  const size_t per_spot = std::size(kWallHeights);
  const size_t stride = strideFor(room.walls.size() * per_spot, max_points);
  std::vector<IlluminancePoint> out;
  for (size_t s = stride / 2; s < room.walls.size(); s += stride) {
    const WallSpot& w = room.walls[s];
    const double height = w.ceiling_y - w.point.y;
    for (const double f : kWallHeights) out.push_back({w.point + Vec3(0.0, f * height, 0.0), w.inward});
  }
  return out;
}

}  // namespace rad
