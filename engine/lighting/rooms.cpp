#include "engine/lighting/rooms.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <optional>

namespace rad {
namespace {

constexpr double kHorizontal = 0.999;     // |n·up| at or above: a floor or a ceiling
constexpr double kVertical = 0.01;        // |n·up| below: a wall
constexpr double kFurniture_m = 2.0;      // no floor stands this close above another; walls reach this high
constexpr double kLintel_m = 2.2;         // a wall starts at most this high above its floor
constexpr double kHeadroom_m = 2.0;       // a floor's ceiling is at least this far above it
constexpr double kSameLevel_m = 0.05;     // floors closer than this in height are one level
constexpr double kWallOffset_m = 0.01;    // the wall spots' distance in front of the wall

double cross2(const Vec2& a, const Vec2& b) { return a.x * b.y - a.y * b.x; }

struct Raster {
  double x0 = 0.0, z0 = 0.0, cell = 0.1;
  int nx = 1, nz = 1;
  int cells() const { return nx * nz; }
  Vec2 centre(int c) const { return {x0 + (c % nx + 0.5) * cell, z0 + (c / nx + 0.5) * cell}; }
  // The neighbour of cell c in direction dir (0 +x, 1 −x, 2 +z, 3 −z), -1 outside.
  int neighbour(int c, int dir) const {
    const int i = c % nx + (dir == 0) - (dir == 1), k = c / nx + (dir == 2) - (dir == 3);
    return i < 0 || k < 0 || i >= nx || k >= nz ? -1 : k * nx + i;
  }
};

const Vec2 kSteps[4] = {{1.0, 0.0}, {-1.0, 0.0}, {0.0, 1.0}, {0.0, -1.0}};

// A horizontal surface over a cell's centre.
struct Surface {
  int cell;
  double y;
  bool up;
  int name;  // index into the room names, -1 when its region names none
};

// A vertical polygon's footprint on the plan and its height range.
struct Wall {
  Vec2 a, b;
  double ymin, ymax;
};

// A floor cell of one level.
struct FloorCell {
  int cell;
  double y, ceiling;
  int name;
  int room = -1;
};

bool isHorizontal(const Polygon& p) { return std::abs(p.normal.y) >= kHorizontal; }
bool isVertical(const Polygon& p) { return std::abs(p.normal.y) < kVertical; }

Raster makeRaster(const std::vector<Polygon>& polygons, const RoomOptions& options) {
  Vec2 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const Polygon& p : polygons)
    if (isHorizontal(p))
      for (const auto& loop : p.loops)
        for (const Vec3& x : loop) {
          lo = glm::min(lo, Vec2(x.x, x.z));
          hi = glm::max(hi, Vec2(x.x, x.z));
        }
  Raster r;
  if (!(lo.x <= hi.x)) return r;
  const Vec2 size = glm::max(hi - lo, Vec2(options.cell_m));
  r.cell = std::max(options.cell_m, std::sqrt(size.x * size.y / static_cast<double>(options.max_cells)));
  r.x0 = lo.x;
  r.z0 = lo.y;
  r.nx = std::max(1, static_cast<int>(std::ceil(size.x / r.cell)));
  r.nz = std::max(1, static_cast<int>(std::ceil(size.y / r.cell)));
  return r;
}

// The cells whose centres lie in the triangle's plan (either winding).
template <class F>
void rasterizeTriangle(const Raster& r, const std::array<Vec3, 3>& p, F&& f) {
  const Vec2 a(p[0].x, p[0].z), b(p[1].x, p[1].z), c(p[2].x, p[2].z);
  const double area = cross2(b - a, c - a);
  if (std::abs(area) < 1e-14) return;
  const Vec2 lo = glm::min(a, glm::min(b, c)), hi = glm::max(a, glm::max(b, c));
  const int i0 = std::max(0, static_cast<int>(std::floor((lo.x - r.x0) / r.cell - 0.5)));
  const int i1 = std::min(r.nx - 1, static_cast<int>(std::ceil((hi.x - r.x0) / r.cell - 0.5)));
  const int k0 = std::max(0, static_cast<int>(std::floor((lo.y - r.z0) / r.cell - 0.5)));
  const int k1 = std::min(r.nz - 1, static_cast<int>(std::ceil((hi.y - r.z0) / r.cell - 0.5)));
  const double s = area > 0.0 ? 1.0 : -1.0, eps = -1e-12 * std::abs(area);
  for (int k = k0; k <= k1; ++k)
    for (int i = i0; i <= i1; ++i) {
      const Vec2 q = r.centre(k * r.nx + i);
      if (s * cross2(b - a, q - a) >= eps && s * cross2(c - b, q - b) >= eps && s * cross2(a - c, q - c) >= eps)
        f(k * r.nx + i);
    }
}

// Cells sorted by index, with the ranges of their entries: first[c]..first[c + 1].
template <class T>
std::vector<int> rangesByCell(std::vector<T>& entries, int cells) {
  std::vector<int> first(static_cast<size_t>(cells) + 1, 0);
  for (const T& e : entries) ++first[static_cast<size_t>(e.cell) + 1];
  for (size_t c = 0; c < static_cast<size_t>(cells); ++c) first[c + 1] += first[c];
  return first;
}

struct Plan {
  Raster raster;
  std::vector<std::string> names;
  std::vector<FloorCell> floors;   // sorted by cell, then height
  std::vector<int> floor_first;
  std::vector<Wall> walls;
  std::vector<std::pair<int, int>> wall_cells;  // (cell, wall), sorted
  std::vector<int> wall_first;
};

std::vector<Surface> horizontalSurfaces(const Scene& scene, const std::vector<Polygon>& polygons, Plan& plan) {
  std::map<std::string, int> name_index;
  std::vector<Surface> out;
  for (const Polygon& p : polygons) {
    if (!isHorizontal(p)) continue;
    int name = -1;
    if (const auto& room = scene.regions[p.region].room; room && p.normal.y > 0.0) {
      const auto [it, inserted] = name_index.emplace(*room, static_cast<int>(plan.names.size()));
      if (inserted) plan.names.push_back(*room);
      name = it->second;
    }
    const double y = p.plane_d / p.normal.y;
    for (const uint32_t t : p.triangles)
      rasterizeTriangle(plan.raster, scene.triangles[t].p, [&](int c) { out.push_back({c, y, p.normal.y > 0.0, name}); });
  }
  std::sort(out.begin(), out.end(), [](const Surface& a, const Surface& b) { return a.cell != b.cell ? a.cell < b.cell : a.y < b.y; });
  return out;
}

// The floors of one cell's surfaces (sorted by height), as the header defines them.
void cellFloors(const Surface* s, const Surface* end, std::vector<FloorCell>& floors) {
  const size_t before = floors.size();
  for (const Surface* f = s; f != end; ++f) {
    if (!f->up) continue;
    const bool on_furniture = std::any_of(s, f, [&](const Surface& o) {
      return o.up && o.y > f->y - kFurniture_m && o.y < f->y - kSameLevel_m;
    });
    const Surface* ceiling = std::find_if(f, end, [&](const Surface& o) { return !o.up && o.y >= f->y + kHeadroom_m; });
    if (on_furniture || ceiling == end) continue;
    if (floors.size() > before && f->y - floors.back().y < kSameLevel_m) {
      if (floors.back().name < 0) floors.back().name = f->name;
      continue;
    }
    floors.push_back({f->cell, f->y, ceiling->y, f->name});
  }
}

void findWalls(const std::vector<Polygon>& polygons, Plan& plan) {
  const Raster& r = plan.raster;
  for (const Polygon& p : polygons) {
    if (!isVertical(p) || p.loops.empty()) continue;
    const Vec2 n = glm::normalize(Vec2(p.normal.x, p.normal.z));
    const Vec2 d(-n.y, n.x);
    double t0 = std::numeric_limits<double>::infinity(), t1 = -t0, o = 0.0, ymin = t0, ymax = -t0;
    size_t count = 0;
    for (const auto& loop : p.loops)
      for (const Vec3& x : loop) {
        const Vec2 q(x.x, x.z);
        t0 = std::min(t0, glm::dot(q, d));
        t1 = std::max(t1, glm::dot(q, d));
        o += glm::dot(q, n);
        ymin = std::min(ymin, x.y);
        ymax = std::max(ymax, x.y);
        ++count;
      }
    o /= static_cast<double>(count);
    const Wall w{o * n + t0 * d, o * n + t1 * d, ymin, ymax};
    const int id = static_cast<int>(plan.walls.size());
    plan.walls.push_back(w);
    // Samples a quarter cell apart find every cell the footprint crosses near a centre line.
    const int steps = 1 + static_cast<int>(std::ceil(glm::length(w.b - w.a) / (0.25 * r.cell)));
    for (int s = 0; s <= steps; ++s) {
      const Vec2 q = w.a + (w.b - w.a) * (static_cast<double>(s) / steps);
      const int i = static_cast<int>(std::floor((q.x - r.x0) / r.cell)), k = static_cast<int>(std::floor((q.y - r.z0) / r.cell));
      for (int dk = -1; dk <= 1; ++dk)
        for (int di = -1; di <= 1; ++di)
          if (i + di >= 0 && k + dk >= 0 && i + di < r.nx && k + dk < r.nz) plan.wall_cells.push_back({(k + dk) * r.nx + i + di, id});
    }
  }
  std::sort(plan.wall_cells.begin(), plan.wall_cells.end());
  plan.wall_cells.erase(std::unique(plan.wall_cells.begin(), plan.wall_cells.end()), plan.wall_cells.end());
  plan.wall_first.assign(static_cast<size_t>(r.cells()) + 1, 0);
  for (const auto& [cell, wall] : plan.wall_cells) ++plan.wall_first[static_cast<size_t>(cell) + 1];
  for (size_t c = 0; c < static_cast<size_t>(r.cells()); ++c) plan.wall_first[c + 1] += plan.wall_first[c];
}

// Where along a → b (0..1) the first wall of the floor at height y crosses; none when none does.
std::optional<double> wallCrossing(const Plan& plan, int cell, const Vec2& a, const Vec2& b, double y) {
  std::optional<double> first;
  const Vec2 r = b - a;
  for (int e = plan.wall_first[static_cast<size_t>(cell)]; e < plan.wall_first[static_cast<size_t>(cell) + 1]; ++e) {
    const Wall& w = plan.walls[static_cast<size_t>(plan.wall_cells[static_cast<size_t>(e)].second)];
    if (w.ymin > y + kLintel_m || w.ymax < y + kFurniture_m) continue;
    const Vec2 s = w.b - w.a;
    const double denom = cross2(r, s);
    if (std::abs(denom) < 1e-12 * glm::length(r) * std::max(glm::length(s), 1e-12)) continue;  // parallel
    const double t = cross2(w.a - a, s) / denom, u = cross2(w.a - a, r) / denom;
    if (t >= 0.0 && t <= 1.0 && u >= -1e-9 && u <= 1.0 + 1e-9 && (!first || t < *first)) first = t;
  }
  return first;
}

int floorAt(const Plan& plan, int cell, double y) {
  for (int f = plan.floor_first[static_cast<size_t>(cell)]; f < plan.floor_first[static_cast<size_t>(cell) + 1]; ++f)
    if (std::abs(plan.floors[static_cast<size_t>(f)].y - y) < kSameLevel_m) return f;
  return -1;
}

// Labels the floor cells: named ones by their name, the others by connected region.
int labelFloors(Plan& plan) {
  for (FloorCell& f : plan.floors) f.room = f.name;
  int rooms = static_cast<int>(plan.names.size());
  const Raster& r = plan.raster;
  for (size_t seed = 0; seed < plan.floors.size(); ++seed) {
    if (plan.floors[seed].room >= 0) continue;
    plan.floors[seed].room = rooms;
    std::deque<size_t> queue{seed};
    while (!queue.empty()) {
      const FloorCell f = plan.floors[queue.front()];
      queue.pop_front();
      for (int dir = 0; dir < 4; ++dir) {
        const int n = r.neighbour(f.cell, dir);
        if (n < 0) continue;
        const int g = floorAt(plan, n, f.y);
        if (g < 0 || plan.floors[static_cast<size_t>(g)].room >= 0) continue;
        const Vec2 a = r.centre(f.cell), b = r.centre(n);
        if (wallCrossing(plan, f.cell, a, b, f.y) || wallCrossing(plan, n, a, b, f.y)) continue;
        plan.floors[static_cast<size_t>(g)].room = rooms;
        queue.push_back(static_cast<size_t>(g));
      }
    }
    ++rooms;
  }
  return rooms;
}

// The spots where the room's cells meet a wall, the wall's own crossing of the centre line.
void addWallSpots(const Plan& plan, const FloorCell& f, Room& room) {
  const Raster& r = plan.raster;
  const Vec2 a = r.centre(f.cell);
  for (int dir = 0; dir < 4; ++dir) {
    const Vec2 b = a + kSteps[dir] * r.cell;
    const int n = r.neighbour(f.cell, dir);
    std::optional<double> t = wallCrossing(plan, f.cell, a, b, f.y);
    if (n >= 0)
      if (const auto tn = wallCrossing(plan, n, a, b, f.y); tn && (!t || *tn < *t)) t = tn;
    if (!t) continue;
    const Vec2 at = a + kSteps[dir] * std::max(0.0, *t * r.cell - kWallOffset_m);
    room.walls.push_back({Vec3(at.x, f.y, at.y), Vec3(-kSteps[dir].x, 0.0, -kSteps[dir].y), f.ceiling});
  }
}

Room makeRoom(const Plan& plan, const std::vector<const FloorCell*>& cells, const RoomOptions&) {
  const Raster& r = plan.raster;
  Room room;
  room.cell = r.cell;
  int i0 = r.nx, i1 = -1, k0 = r.nz, k1 = -1;
  double y = 0.0;
  for (const FloorCell* f : cells) {
    i0 = std::min(i0, f->cell % r.nx);
    i1 = std::max(i1, f->cell % r.nx);
    k0 = std::min(k0, f->cell / r.nx);
    k1 = std::max(k1, f->cell / r.nx);
    y += f->y;
  }
  room.floor_y = y / static_cast<double>(cells.size());
  room.nx = i1 - i0 + 1;
  room.nz = k1 - k0 + 1;
  room.x0 = r.x0 + i0 * r.cell;
  room.z0 = r.z0 + k0 * r.cell;
  room.mask.assign(static_cast<size_t>(room.nx) * static_cast<size_t>(room.nz), 0);
  room.ceiling_y.assign(room.mask.size(), 0.0);
  for (const FloorCell* f : cells) {
    const size_t at = static_cast<size_t>(f->cell / r.nx - k0) * static_cast<size_t>(room.nx) + static_cast<size_t>(f->cell % r.nx - i0);
    room.mask[at] = 1;
    room.ceiling_y[at] = f->ceiling;
    addWallSpots(plan, *f, room);
  }
  room.floor_area_m2 = static_cast<double>(cells.size()) * r.cell * r.cell;
  return room;
}

}  // namespace

bool Room::contains(double x, double z) const {
  const int i = static_cast<int>(std::floor((x - x0) / cell)), k = static_cast<int>(std::floor((z - z0) / cell));
  return i >= 0 && k >= 0 && i < nx && k < nz && mask[static_cast<size_t>(k) * static_cast<size_t>(nx) + static_cast<size_t>(i)];
}

bool Room::containsDisc(double x, double z, double radius) const {
  if (!contains(x, z)) return false;
  const int reach = static_cast<int>(std::ceil(radius / cell)) + 1;
  const int ic = static_cast<int>(std::floor((x - x0) / cell)), kc = static_cast<int>(std::floor((z - z0) / cell));
  for (int k = kc - reach; k <= kc + reach; ++k)
    for (int i = ic - reach; i <= ic + reach; ++i) {
      const double cx = x0 + (i + 0.5) * cell, cz = z0 + (k + 0.5) * cell;
      if ((cx - x) * (cx - x) + (cz - z) * (cz - z) >= radius * radius) continue;
      if (i < 0 || k < 0 || i >= nx || k >= nz || !mask[static_cast<size_t>(k) * static_cast<size_t>(nx) + static_cast<size_t>(i)]) return false;
    }
  return true;
}

std::vector<Room> findRooms(const Scene& scene, const std::vector<Polygon>& polygons, const RoomOptions& options) {
  Plan plan;
  plan.raster = makeRaster(polygons, options);
  std::vector<Surface> surfaces = horizontalSurfaces(scene, polygons, plan);
  const std::vector<int> first = rangesByCell(surfaces, plan.raster.cells());
  for (int c = 0; c < plan.raster.cells(); ++c)
    cellFloors(surfaces.data() + first[static_cast<size_t>(c)], surfaces.data() + first[static_cast<size_t>(c) + 1], plan.floors);
  surfaces = {};
  plan.floor_first = rangesByCell(plan.floors, plan.raster.cells());
  findWalls(polygons, plan);
  const int labels = labelFloors(plan);

  std::vector<std::vector<const FloorCell*>> cells(static_cast<size_t>(labels));
  for (const FloorCell& f : plan.floors) cells[static_cast<size_t>(f.room)].push_back(&f);
  std::vector<Room> rooms;
  int automatic = 0;
  for (int label = 0; label < labels; ++label) {
    const auto& c = cells[static_cast<size_t>(label)];
    const bool named = label < static_cast<int>(plan.names.size());
    if (c.empty() || (!named && static_cast<double>(c.size()) * plan.raster.cell * plan.raster.cell < options.min_area_m2))
      continue;
    Room room = makeRoom(plan, c, options);
    room.named = named;
    room.name = named ? plan.names[static_cast<size_t>(label)] : "room " + std::to_string(++automatic);
    rooms.push_back(std::move(room));
  }
  return rooms;
}

const Room* roomAt(const std::vector<Room>& rooms, const Vec3& x) {
  constexpr double kStorey_m = 3.5;
  const Room* best = nullptr;
  for (const Room& r : rooms)
    if (x.y >= r.floor_y - kSameLevel_m && x.y - r.floor_y <= kStorey_m && r.contains(x.x, x.z) &&
        (!best || r.floor_y > best->floor_y))
      best = &r;
  return best;
}

}  // namespace rad
