#include "engine/lighting/grid_layout.h"

namespace rad {
namespace {

const Vec3 kUp{0.0, 1.0, 0.0};

// The grid's room (named, or the one under its centre) and its height above that room's floor.
void placeInRoom(CalcGrid& g, const std::optional<std::string>& room, const std::vector<Room>& rooms) {
  const Vec3 centre = g.origin + 0.5 * (g.nu * g.pu * g.u + g.nv * g.pv * g.v);
  const Room* r = nullptr;
  if (room) {
    for (const Room& candidate : rooms)
      if (candidate.name == *room) r = &candidate;
  } else {
    r = roomAt(rooms, centre);
  }
  g.room = room ? room : (r ? std::optional<std::string>(r->name) : std::nullopt);
  g.height_m = r ? centre.y - r->floor_y : centre.y;
}

}  // namespace

std::optional<CalcGrid> workPlaneGrid(const Room& room, double height, double band) {
  const double lx = room.nx * room.cell - 2.0 * band, lz = room.nz * room.cell - 2.0 * band;
  if (lx <= 0.0 || lz <= 0.0) return std::nullopt;
  const Vec3 origin(room.x0 + band, room.floor_y + height, room.z0 + band);
  CalcGrid g = rectangleGrid(origin, Vec3(lx, 0.0, 0.0), Vec3(0.0, 0.0, lz));
  g.normal = kUp;
  g.name = room.name + " work plane";
  g.room = room.name;
  g.height_m = height;
  // The band reaches the edge of the cells outside the room, half a cell short of their centres.
  const double radius = band + 0.5 * room.cell;
  for (int j = 0; j < g.nv; ++j)
    for (int i = 0; i < g.nu; ++i) {
      const Vec3 x = g.point(i, j);
      g.inside[static_cast<size_t>(j * g.nu + i)] = room.containsDisc(x.x, x.z, radius) ? 1 : 0;
    }
  if (g.insideCount() == 0) return std::nullopt;
  return g;
}

CalcGrid userGrid(const UserGrid& spec, const std::vector<Room>& rooms) {
  CalcGrid g = rectangleGrid(spec.origin, spec.u, spec.v, spec.spacing_u, spec.spacing_v);
  g.name = spec.name;
  g.kind = spec.kind;
  g.source = spec.source;
  g.task_area = spec.task_area;
  if (spec.kind != GridKind::vertical) g.normal = kUp;
  placeInRoom(g, spec.room, rooms);
  return g;
}

CalcGrid surroundingGrid(const CalcGrid& task, const UserGrid& spec) {
  const double b = spec.surrounding_m;
  const Vec3 side_u = (task.nu * task.pu + 2.0 * b) * task.u, side_v = (task.nv * task.pv + 2.0 * b) * task.v;
  CalcGrid g = rectangleGrid(task.origin - b * task.u - b * task.v, side_u, side_v);
  g.name = task.name + " surrounding";
  g.room = task.room;
  g.kind = task.kind;
  g.source = task.source;
  g.normal = task.normal;
  g.height_m = task.height_m;
  const double lu = task.nu * task.pu, lv = task.nv * task.pv;
  for (int j = 0; j < g.nv; ++j)
    for (int i = 0; i < g.nu; ++i) {
      const Vec3 d = g.point(i, j) - task.origin;
      const double a = glm::dot(d, task.u), c = glm::dot(d, task.v);
      const bool in_task = a > 0.0 && a < lu && c > 0.0 && c < lv;
      g.inside[static_cast<size_t>(j * g.nu + i)] = in_task ? 0 : 1;
    }
  return g;
}

}  // namespace rad
