#include "tests/scenes/building_generator.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#ifndef RADIOSITY_TEST_DATA
#define RADIOSITY_TEST_DATA "tests/data"
#endif

namespace rad::scenes {
namespace {

namespace fs = std::filesystem;
using glm::dvec3;

// ---- deterministic randomness ----------------------------------------------------------
// std::mt19937_64's sequence is fixed by the standard, its distributions are not: the
// mapping from 64-bit words to numbers is ours, so every standard library gives the same file.
class Random {
 public:
  explicit Random(uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  size_t below(size_t n) { return static_cast<size_t>(engine_() % n); }
  template <class T>
  void shuffle(std::vector<T>& v) {  // Fisher–Yates with our own index mapping
    for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[below(i)]);
  }

 private:
  std::mt19937_64 engine_;
};

// SplitMix64 finaliser: independent streams per room from (seed, room), so a room's contents
// do not depend on how many numbers earlier rooms drew.
uint64_t mix(uint64_t seed, uint64_t stream) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// ---- furniture dimensions (metres) -------------------------------------------------------
constexpr double kDeskTop = 0.75, kDeskThickness = 0.03, kLeg = 0.05;
constexpr double kSeat = 0.45, kSeatThickness = 0.05, kBackTop = 0.9;
// A workstation (desk at -z, chair at +z of its centre) fits in this circle about its centre.
constexpr double kWorkstationRadius = 0.82;
constexpr double kCell = 2.0;           // furniture grid: one workstation per cell at most
constexpr double kClearance = 0.05;     // between a workstation's circle and its cell's edge
constexpr double kDoorWidth = 0.9, kDoorHeight = 2.1;
constexpr double kSill = 0.9, kHead = 2.2, kMinGap = 0.3;
constexpr double kLuminaireDrop = 0.1;  // below the ceiling

enum MaterialId { kFloor, kWall, kCeiling, kDesk, kChair, kMaterialCount };
struct MaterialDef {
  const char* name;
  std::array<double, 3> colour;
};
constexpr MaterialDef kMaterials[kMaterialCount] = {
    {"floor", {0.30, 0.28, 0.25}}, {"wall", {0.70, 0.70, 0.68}}, {"ceiling", {0.80, 0.80, 0.80}},
    {"desk", {0.55, 0.40, 0.25}},  {"chair", {0.15, 0.15, 0.18}}};

// ---- meshes ----------------------------------------------------------------------------

// Room-local triangles of one material; every quad has its own four vertices (flat shading,
// no shared corners across creases).
struct MeshPart {
  std::vector<float> positions;
  std::vector<uint32_t> indices;
  size_t vertices() const { return positions.size() / 3; }
  size_t triangles() const { return indices.size() / 3; }
  // Quad a-b-c-d, counter-clockwise seen from its front.
  void quad(const dvec3& a, const dvec3& b, const dvec3& c, const dvec3& d) {
    const auto base = static_cast<uint32_t>(vertices());
    for (const dvec3& p : {a, b, c, d})
      positions.insert(positions.end(), {float(p.x), float(p.y), float(p.z)});
    indices.insert(indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
};

struct RoomMesh {
  MeshPart parts[kMaterialCount];
};

// An axis-aligned rectangle in the plane `axis` = at, over [a0, a1] × [b0, b1] of the next two
// axes (cyclic), facing +axis or −axis; `place` maps it into the room.
template <class Place>
void axisRect(MeshPart& part, int axis, double at, double a0, double a1, double b0, double b1,
              bool positive, const Place& place) {
  const int ia = (axis + 1) % 3, ib = (axis + 2) % 3;
  auto point = [&](double a, double b) {
    dvec3 p(0.0);
    p[axis] = at;
    p[ia] = a;
    p[ib] = b;
    return place(p);
  };
  // e_ia × e_ib = e_axis: this order faces +axis.
  if (positive) part.quad(point(a0, b0), point(a1, b0), point(a1, b1), point(a0, b1));
  else part.quad(point(a0, b0), point(a0, b1), point(a1, b1), point(a1, b0));
}

// The outward faces of the box [lo, hi]; `top` or `bottom` false leaves that face out where it
// would be hidden against what the box stands on or carries (legs, a chair's back).
template <class Place>
void box(MeshPart& part, const dvec3& lo, const dvec3& hi, bool top, bool bottom, const Place& place) {
  axisRect(part, 0, lo.x, lo.y, hi.y, lo.z, hi.z, false, place);
  axisRect(part, 0, hi.x, lo.y, hi.y, lo.z, hi.z, true, place);
  axisRect(part, 2, lo.z, lo.x, hi.x, lo.y, hi.y, false, place);
  axisRect(part, 2, hi.z, lo.x, hi.x, lo.y, hi.y, true, place);
  if (bottom) axisRect(part, 1, lo.y, lo.z, hi.z, lo.x, hi.x, false, place);
  if (top) axisRect(part, 1, hi.y, lo.z, hi.z, lo.x, hi.x, true, place);
}

template <class Place>
void legs(MeshPart& part, double x0, double x1, double z0, double z1, double height, const Place& place) {
  for (const double x : {x0, x1 - kLeg})
    for (const double z : {z0, z1 - kLeg})
      box(part, dvec3(x, 0.0, z), dvec3(x + kLeg, height, z + kLeg), false, false, place);
}

// Desk over x ∈ [-0.6, 0.6], z ∈ [-0.55, 0.05]; chair over x ∈ [-0.225, 0.225], z ∈ [0.15, 0.6],
// its back at the +z edge. All inside kWorkstationRadius.
void workstation(RoomMesh& mesh, const Workstation& w) {
  const double c = std::cos(w.angle), s = std::sin(w.angle);
  const auto place = [&](const dvec3& p) {
    return dvec3(w.x + c * p.x + s * p.z, p.y, w.z - s * p.x + c * p.z);
  };
  MeshPart& desk = mesh.parts[kDesk];
  box(desk, dvec3(-0.6, kDeskTop - kDeskThickness, -0.55), dvec3(0.6, kDeskTop, 0.05), true, true, place);
  legs(desk, -0.6, 0.6, -0.55, 0.05, kDeskTop - kDeskThickness, place);
  MeshPart& chair = mesh.parts[kChair];
  box(chair, dvec3(-0.225, kSeat - kSeatThickness, 0.15), dvec3(0.225, kSeat, 0.6), true, true, place);
  legs(chair, -0.225, 0.225, 0.15, 0.6, kSeat - kSeatThickness, place);
  // The back stands on the seat: no bottom face pressed against the seat's top.
  box(chair, dvec3(-0.225, kSeat, 0.55), dvec3(0.225, kBackTop, 0.6), true, false, place);
}

size_t workstationTriangles() {
  RoomMesh mesh;
  workstation(mesh, Workstation{});
  return mesh.parts[kDesk].triangles() + mesh.parts[kChair].triangles();
}

// A wall's frame in the room: x(u, v) = origin + u·along + v·up, front (into the room) along × up.
struct WallFrame {
  dvec3 origin, along;
  double length;
};

WallFrame wallFrame(int side, double w, double d) {
  switch (side) {
    case kMinusX: return {dvec3(0, 0, d), dvec3(0, 0, -1), d};
    case kPlusX: return {dvec3(w, 0, 0), dvec3(0, 0, 1), d};
    case kMinusZ: return {dvec3(0, 0, 0), dvec3(1, 0, 0), w};
    default: return {dvec3(w, 0, d), dvec3(-1, 0, 0), w};
  }
}

// The wall rectangle minus its openings, cut along every opening edge into a grid of cells:
// conforming (no T-junctions inside the wall) and, with openings kMinGap apart, no cell thinner
// than 0.3 m, so no triangle is worse than about 1:20.
template <class Emit>
void wallCells(const std::vector<Opening>& openings, double length, double height, const Emit& emit) {
  std::vector<double> us{0.0, length}, vs{0.0, height};
  for (const Opening& o : openings) {
    us.insert(us.end(), {o.u0, o.u1});
    vs.insert(vs.end(), {o.v0, o.v1});
  }
  for (auto* lines : {&us, &vs}) {
    std::sort(lines->begin(), lines->end());
    lines->erase(std::unique(lines->begin(), lines->end()), lines->end());
  }
  for (size_t j = 0; j + 1 < vs.size(); ++j)
    for (size_t i = 0; i + 1 < us.size(); ++i) {
      const double uc = 0.5 * (us[i] + us[i + 1]), vc = 0.5 * (vs[j] + vs[j + 1]);
      const bool hole = std::any_of(openings.begin(), openings.end(), [&](const Opening& o) {
        return uc > o.u0 && uc < o.u1 && vc > o.v0 && vc < o.v1;
      });
      if (!hole) emit(us[i], us[i + 1], vs[j], vs[j + 1]);
    }
}

size_t wallTriangles(const std::vector<Opening>& openings, double length, double height) {
  size_t cells = 0;
  wallCells(openings, length, height, [&](double, double, double, double) { ++cells; });
  return 2 * cells;
}

constexpr size_t kRevealTriangles = 8;  // a door's lining: two jambs, head, threshold

// Floor, ceiling, walls with their holes, and the linings of the doors this room carries.
void roomShell(RoomMesh& mesh, const Room& room, const BuildingSpec& spec) {
  const double w = spec.room_width, d = spec.room_depth, h = spec.room_height, g = spec.wall_gap;
  const auto same = [](const dvec3& p) { return p; };
  axisRect(mesh.parts[kFloor], 1, 0.0, 0.0, d, 0.0, w, true, same);
  axisRect(mesh.parts[kCeiling], 1, h, 0.0, d, 0.0, w, false, same);
  for (int side = 0; side < 4; ++side) {
    const WallFrame f = wallFrame(side, w, d);
    const dvec3 up(0, 1, 0);
    wallCells(room.openings[side], f.length, h, [&](double u0, double u1, double v0, double v1) {
      mesh.parts[kWall].quad(f.origin + u0 * f.along + v0 * up, f.origin + u1 * f.along + v0 * up,
                             f.origin + u1 * f.along + v1 * up, f.origin + u0 * f.along + v1 * up);
    });
  }
  // Linings close the tunnel between this room's wall and its neighbour's, so that no light
  // reaches the cavity between the double walls (it would reach other rooms' backs there).
  MeshPart& wall = mesh.parts[kWall];
  if (room.door_reveal[kPlusX]) {
    const Opening& o = room.openings[kPlusX].front();  // u = z on this wall
    axisRect(wall, 2, o.u0, w, w + g, 0.0, o.v1, true, same);
    axisRect(wall, 2, o.u1, w, w + g, 0.0, o.v1, false, same);
    axisRect(wall, 1, o.v1, o.u0, o.u1, w, w + g, false, same);
    axisRect(wall, 1, 0.0, o.u0, o.u1, w, w + g, true, same);
  }
  if (room.door_reveal[kPlusZ]) {
    const Opening& o = room.openings[kPlusZ].front();  // u = w − x on this wall
    const double x0 = w - o.u1, x1 = w - o.u0;
    axisRect(wall, 0, x0, 0.0, o.v1, d, d + g, true, same);
    axisRect(wall, 0, x1, 0.0, o.v1, d, d + g, false, same);
    axisRect(wall, 1, o.v1, d, d + g, x0, x1, false, same);
    axisRect(wall, 1, 0.0, d, d + g, x0, x1, true, same);
  }
}

RoomMesh roomMesh(const Room& room, const BuildingSpec& spec) {
  RoomMesh mesh;
  roomShell(mesh, room, spec);
  for (const Workstation& w : room.workstations) workstation(mesh, w);
  return mesh;
}

// ---- layout ----------------------------------------------------------------------------

size_t roomIndex(const Building& b, int floor, int ix, int iz) {
  return (static_cast<size_t>(floor) * b.rooms_z + iz) * b.rooms_x + ix;
}

void chooseGrid(Building& b, size_t per_room_estimate) {
  const double rooms = std::max(2.0, std::round(double(b.spec.target_triangles) / double(per_room_estimate)));
  b.rooms_z = rooms >= 24 ? 3 : 2;  // three rows: the middle one has no facade
  b.floors = static_cast<int>(std::clamp(std::round(std::sqrt(rooms / (b.rooms_z * 4.0))), 1.0, 200.0));
  b.rooms_x = std::max(2, static_cast<int>(std::round(rooms / (b.floors * b.rooms_z))));
}

void placeRooms(Building& b) {
  const BuildingSpec& s = b.spec;
  for (int f = 0; f < b.floors; ++f)
    for (int iz = 0; iz < b.rooms_z; ++iz)
      for (int ix = 0; ix < b.rooms_x; ++ix) {
        Room r;
        r.floor = f;
        r.ix = ix;
        r.iz = iz;
        r.size = dvec3(s.room_width, s.room_height, s.room_depth);
        r.origin = dvec3(ix * (s.room_width + s.wall_gap), f * (s.room_height + s.slab),
                         iz * (s.room_depth + s.wall_gap));
        b.rooms.push_back(r);
      }
}

void sealRooms(Building& b, Random& random) {
  const size_t per_floor = static_cast<size_t>(b.rooms_x) * b.rooms_z;
  const size_t count = std::max<size_t>(1, per_floor / static_cast<size_t>(std::max(1, b.spec.sealed_one_in)));
  for (int f = 0; f < b.floors; ++f) {
    std::vector<size_t> order(per_floor);
    for (size_t i = 0; i < per_floor; ++i) order[i] = roomIndex(b, f, 0, 0) + i;
    random.shuffle(order);
    for (size_t i = 0; i < count; ++i) b.rooms[order[i]].sealed = true;
  }
}

// A door in the wall between `a` (its +side) and `b` (its −side), the same hole in both walls.
void addDoor(Room& a, Room& b, int plus_side, double length, Random& random) {
  const double u0 = random.uniform(kMinGap, length - kMinGap - kDoorWidth);
  a.openings[plus_side].push_back({u0, u0 + kDoorWidth, 0.0, kDoorHeight});
  // The neighbour's wall runs the other way (both face into their rooms).
  b.openings[plus_side - 1].push_back({length - u0 - kDoorWidth, length - u0, 0.0, kDoorHeight});
  a.door_reveal[plus_side] = true;
}

void cutDoors(Building& bld, Random& random) {
  const BuildingSpec& s = bld.spec;
  for (int f = 0; f < bld.floors; ++f)
    for (int iz = 0; iz < bld.rooms_z; ++iz)
      for (int ix = 0; ix < bld.rooms_x; ++ix) {
        Room& a = bld.rooms[roomIndex(bld, f, ix, iz)];
        if (ix + 1 < bld.rooms_x) {
          Room& b = bld.rooms[roomIndex(bld, f, ix + 1, iz)];
          const double roll = random.uniform();
          if (!a.sealed && !b.sealed && roll < s.door_probability) addDoor(a, b, kPlusX, s.room_depth, random);
        }
        if (iz + 1 < bld.rooms_z) {
          Room& b = bld.rooms[roomIndex(bld, f, ix, iz + 1)];
          const double roll = random.uniform();
          if (!a.sealed && !b.sealed && roll < s.door_probability) addDoor(a, b, kPlusZ, s.room_width, random);
        }
      }
}

// Windows share a facade wall in equal bays, one per bay, with kMinGap at least around each.
void cutWindows(Room& r, int side, double length, Random& random) {
  const int bays = std::max(1, static_cast<int>(length / 2.4));
  const double bay = length / bays;
  for (int k = 0; k < bays; ++k) {
    const double width = random.uniform(1.0, std::min(1.8, bay - 2 * kMinGap));
    const double slack = bay - width - 2 * kMinGap;
    const double u0 = k * bay + kMinGap + random.uniform(0.0, slack);
    r.openings[side].push_back({u0, u0 + width, kSill, kHead});
  }
}

void cutFacades(Building& b, uint64_t seed) {
  const BuildingSpec& s = b.spec;
  for (size_t i = 0; i < b.rooms.size(); ++i) {
    Room& r = b.rooms[i];
    if (r.sealed) continue;
    Random random(mix(seed, 2 * i));
    if (r.ix == 0) cutWindows(r, kMinusX, s.room_depth, random);
    if (r.ix == b.rooms_x - 1) cutWindows(r, kPlusX, s.room_depth, random);
    if (r.iz == 0) cutWindows(r, kMinusZ, s.room_width, random);
    if (r.iz == b.rooms_z - 1) cutWindows(r, kPlusZ, s.room_width, random);
  }
}

size_t shellTriangles(const Room& r, const BuildingSpec& s) {
  size_t t = 4;  // floor and ceiling
  for (int side = 0; side < 4; ++side) {
    const double length = side < 2 ? s.room_depth : s.room_width;
    t += wallTriangles(r.openings[side], length, s.room_height);
    if (r.door_reveal[side]) t += kRevealTriangles;
  }
  return t;
}

void lightRooms(Building& b) {
  const BuildingSpec& s = b.spec;
  const int per_room = std::max(1, static_cast<int>(std::round(s.room_width / 3.0)));
  for (Room& r : b.rooms) {
    if (r.sealed) continue;
    for (int k = 0; k < per_room; ++k)
      r.luminaires.emplace_back((k + 0.5) * s.room_width / per_room, s.room_height - kLuminaireDrop,
                                0.5 * s.room_depth);
  }
}

// The furniture budget left after the shells, spread evenly, a cell per workstation in a
// random cell at a random turn: its circle stays inside the cell, so it never meets a wall,
// another workstation or the room's centre (the calculation point).
void furnish(Building& b, size_t shell_triangles, uint64_t seed) {
  const BuildingSpec& s = b.spec;
  const int cx = std::max(1, static_cast<int>(s.room_width / kCell));
  const int cz = std::max(1, static_cast<int>(s.room_depth / kCell));
  const double cw = s.room_width / cx, cd = s.room_depth / cz;
  const double jitter = 0.5 * std::min(cw, cd) - kWorkstationRadius - kClearance;
  if (jitter < 0.0) return;  // cells too small for a workstation: planBuilding's minimum room prevents it
  const size_t per_set = workstationTriangles();
  const size_t budget = b.spec.target_triangles > shell_triangles ? b.spec.target_triangles - shell_triangles : 0;
  const size_t capacity = b.rooms.size() * static_cast<size_t>(cx * cz);
  const size_t sets = std::min(capacity, (budget + per_set / 2) / per_set);
  std::vector<size_t> extra(b.rooms.size());
  for (size_t i = 0; i < extra.size(); ++i) extra[i] = i;
  Random order(mix(seed, std::numeric_limits<uint32_t>::max()));
  order.shuffle(extra);
  std::vector<size_t> count(b.rooms.size(), sets / b.rooms.size());
  for (size_t i = 0; i < sets % b.rooms.size(); ++i) ++count[extra[i]];
  for (size_t i = 0; i < b.rooms.size(); ++i) {
    Random random(mix(seed, 2 * i + 1));
    std::vector<int> cells(static_cast<size_t>(cx * cz));
    for (size_t c = 0; c < cells.size(); ++c) cells[c] = static_cast<int>(c);
    random.shuffle(cells);
    for (size_t k = 0; k < count[i]; ++k) {
      const int cell = cells[k];
      Workstation w;
      w.x = (cell % cx + 0.5) * cw + random.uniform(-jitter, jitter);
      w.z = (cell / cx + 0.5) * cd + random.uniform(-jitter, jitter);
      w.angle = random.uniform(0.0, 2.0 * std::numbers::pi);
      b.rooms[i].workstations.push_back(w);
    }
  }
  b.workstations = sets;
}

// ---- glb -------------------------------------------------------------------------------

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class GlbBuffer {
 public:
  // Views are filled one after another; each starts 4-byte aligned.
  size_t append(const void* data, size_t bytes) {
    data_.resize((data_.size() + 3) & ~size_t(3), 0);
    const size_t at = data_.size();
    const auto* p = static_cast<const unsigned char*>(data);
    data_.insert(data_.end(), p, p + bytes);
    return at;
  }
  size_t size() const { return data_.size(); }
  std::vector<unsigned char> take() { return std::move(data_); }

 private:
  std::vector<unsigned char> data_;
};

// Positions of every room in one view (shared by many accessors: byteStride required), indices
// in another, and the IES profile in a third: three views instead of tens of thousands.
class ModelWriter {
 public:
  explicit ModelWriter(tinygltf::Model& model) : model_(model) {}

  tinygltf::Primitive primitive(const MeshPart& part, int material) {
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = material;
    prim.attributes["POSITION"] = positionAccessor(part);
    prim.indices = indexAccessor(part);
    return prim;
  }

  // Called once all primitives are in: makes the views and the buffer.
  int finish(const std::string& ies) {
    const int positions = view(positions_, TINYGLTF_TARGET_ARRAY_BUFFER, 12);
    const int indices = view(indices_, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, 0);
    GlbBuffer profile;
    profile.append(ies.data(), ies.size());
    const int ies_view = view(profile, 0, 0);
    for (const int a : position_accessors_) model_.accessors[static_cast<size_t>(a)].bufferView = positions;
    for (const int a : index_accessors_) model_.accessors[static_cast<size_t>(a)].bufferView = indices;
    tinygltf::Buffer buffer;
    buffer.data = std::move(all_);
    model_.buffers.push_back(std::move(buffer));
    return ies_view;
  }

 private:
  int positionAccessor(const MeshPart& part) {
    tinygltf::Accessor a;
    a.byteOffset = positions_.append(part.positions.data(), part.positions.size() * sizeof(float));
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = TINYGLTF_TYPE_VEC3;
    a.count = part.vertices();
    a.minValues.assign(3, std::numeric_limits<double>::infinity());
    a.maxValues.assign(3, -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < part.positions.size(); ++i) {
      a.minValues[i % 3] = std::min(a.minValues[i % 3], double(part.positions[i]));
      a.maxValues[i % 3] = std::max(a.maxValues[i % 3], double(part.positions[i]));
    }
    model_.accessors.push_back(a);
    position_accessors_.push_back(static_cast<int>(model_.accessors.size() - 1));
    return position_accessors_.back();
  }

  int indexAccessor(const MeshPart& part) {
    tinygltf::Accessor a;
    a.type = TINYGLTF_TYPE_SCALAR;
    a.count = part.indices.size();
    if (part.vertices() <= std::numeric_limits<uint16_t>::max()) {
      std::vector<uint16_t> narrow(part.indices.begin(), part.indices.end());
      a.byteOffset = indices_.append(narrow.data(), narrow.size() * sizeof(uint16_t));
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    } else {
      a.byteOffset = indices_.append(part.indices.data(), part.indices.size() * sizeof(uint32_t));
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    }
    model_.accessors.push_back(a);
    index_accessors_.push_back(static_cast<int>(model_.accessors.size() - 1));
    return index_accessors_.back();
  }

  int view(GlbBuffer& part, int target, int stride) {
    std::vector<unsigned char> bytes = part.take();
    all_.resize((all_.size() + 3) & ~size_t(3), 0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = all_.size();
    v.byteLength = bytes.size();
    v.byteStride = static_cast<size_t>(stride);
    v.target = target;
    all_.insert(all_.end(), bytes.begin(), bytes.end());
    model_.bufferViews.push_back(v);
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  tinygltf::Model& model_;
  GlbBuffer positions_, indices_;
  std::vector<unsigned char> all_;
  std::vector<int> position_accessors_, index_accessors_;
};

void addMaterials(tinygltf::Model& model) {
  for (const MaterialDef& def : kMaterials) {
    tinygltf::Material m;
    m.name = def.name;
    m.pbrMetallicRoughness.baseColorFactor = {def.colour[0], def.colour[1], def.colour[2], 1.0};
    m.pbrMetallicRoughness.metallicFactor = 0.0;
    m.pbrMetallicRoughness.roughnessFactor = 1.0;
    m.doubleSided = false;  // each room's surfaces face into it; the backs are never lit
    model.materials.push_back(m);
  }
}

tinygltf::Value roomExtras(const Room& r) {
  return tinygltf::Value(tinygltf::Value::Object{{"floor", tinygltf::Value(r.floor)},
                                                 {"x", tinygltf::Value(r.ix)},
                                                 {"z", tinygltf::Value(r.iz)},
                                                 {"sealed", tinygltf::Value(r.sealed)}});
}

// A luminaire node: −Z (nadir) turned to world −Y by −90° about +X; C0 stays along world +X.
int addLuminaire(tinygltf::Model& model, const Room& r, size_t k) {
  tinygltf::Node n;
  n.name = r.name() + " luminaire " + std::to_string(k);
  const glm::dvec3& p = r.luminaires[k];
  n.translation = {p.x, p.y, p.z};
  const double h = std::sqrt(0.5);
  n.rotation = {-h, 0.0, 0.0, h};
  n.extensions["EXT_lights_ies"] = tinygltf::Value(tinygltf::Value::Object{{"light", tinygltf::Value(0)}});
  model.nodes.push_back(n);
  return static_cast<int>(model.nodes.size() - 1);
}

void addRoom(tinygltf::Model& model, ModelWriter& writer, tinygltf::Scene& scene, const Room& r,
             const BuildingSpec& spec, size_t& triangles) {
  const RoomMesh mesh = roomMesh(r, spec);
  tinygltf::Mesh m;
  m.name = r.name();
  for (int id = 0; id < kMaterialCount; ++id) {
    const MeshPart& part = mesh.parts[id];
    if (part.indices.empty()) continue;
    triangles += part.triangles();
    m.primitives.push_back(writer.primitive(part, id));
  }
  model.meshes.push_back(std::move(m));
  tinygltf::Node node;
  node.name = r.name();
  node.mesh = static_cast<int>(model.meshes.size() - 1);
  node.translation = {r.origin.x, r.origin.y, r.origin.z};  // local positions stay small floats
  node.extras = roomExtras(r);
  model.nodes.push_back(node);
  const int index = static_cast<int>(model.nodes.size() - 1);
  scene.nodes.push_back(index);
  for (size_t k = 0; k < r.luminaires.size(); ++k) {
    const int child = addLuminaire(model, r, k);
    model.nodes[static_cast<size_t>(index)].children.push_back(child);
  }
}

fs::path defaultIes() { return fs::path(RADIOSITY_TEST_DATA) / "photometry/ies/mgf_luminar.ies"; }

std::string formatNumber(double x) {
  std::ostringstream out;
  out << std::setprecision(10) << x;
  return out.str();
}

}  // namespace

std::string Room::name() const {
  return "room f" + std::to_string(floor) + " x" + std::to_string(ix) + " z" + std::to_string(iz) +
         (sealed ? " sealed" : "");
}

glm::dvec3 Room::centre(double height) const {
  return origin + glm::dvec3(0.5 * size.x, height, 0.5 * size.z);
}

Building planBuilding(const BuildingSpec& spec) {
  if (spec.target_triangles < 500) throw std::invalid_argument("target_triangles: at least 500");
  if (!(spec.room_width >= 4.0 && spec.room_depth >= 4.0 && spec.room_height >= 2.5))
    throw std::invalid_argument("rooms must be at least 4 × 4 × 2.5 m");
  Building b;
  b.spec = spec;
  if (b.spec.ies.empty()) b.spec.ies = defaultIes();
  const size_t per_set = workstationTriangles();
  chooseGrid(b, 40 + 4 * per_set);  // a shell is about 40 triangles; 4 of 6 cells furnished
  placeRooms(b);
  Random random(mix(spec.seed, uint64_t{1} << 40));
  sealRooms(b, random);
  cutDoors(b, random);
  cutFacades(b, spec.seed);
  lightRooms(b);
  size_t shells = 0;
  for (const Room& r : b.rooms) {
    shells += shellTriangles(r, b.spec);
    b.sealed_rooms += r.sealed;
    b.luminaires += r.luminaires.size();
    for (int side = 0; side < 4; ++side) {
      b.doors += r.door_reveal[side];  // each door is lined by one of its two rooms
      for (const Opening& o : r.openings[side]) b.windows += o.v0 > 0.0;  // doors start at the floor
    }
  }
  furnish(b, shells, spec.seed);
  b.triangles = shells + b.workstations * per_set;
  return b;
}

void writeBuildingGlb(const Building& building, const fs::path& out) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "radiosity building_generator";
  model.asset.extras = tinygltf::Value(tinygltf::Value::Object{
      {"seed", tinygltf::Value(std::to_string(building.spec.seed))},
      {"target_triangles", tinygltf::Value(std::to_string(building.spec.target_triangles))}});
  addMaterials(model);
  ModelWriter writer(model);
  tinygltf::Scene scene;
  scene.name = "building";
  size_t triangles = 0;
  for (const Room& r : building.rooms) addRoom(model, writer, scene, r, building.spec, triangles);
  if (triangles != building.triangles)
    throw std::logic_error("building: wrote " + std::to_string(triangles) + " triangles, planned " +
                           std::to_string(building.triangles));
  const int ies_view = writer.finish(readFile(building.spec.ies));
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  model.extensionsUsed.push_back("EXT_lights_ies");
  tinygltf::Value::Object light{{"name", tinygltf::Value(building.spec.ies.stem().string())},
                                {"bufferView", tinygltf::Value(ies_view)},
                                {"mimeType", tinygltf::Value(std::string("application/x-ies-lm-63"))}};
  model.extensions["EXT_lights_ies"] = tinygltf::Value(
      tinygltf::Value::Object{{"lights", tinygltf::Value(tinygltf::Value::Array{tinygltf::Value(light)})}});

  std::ostringstream stream;
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&model, stream, /*prettyPrint=*/false, /*writeBinary=*/true))
    throw std::runtime_error(out.string() + ": cannot serialise the glb");
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  std::ofstream file(out, std::ios::binary);
  file << stream.str();
  if (!file) throw std::runtime_error(out.string() + ": cannot write the file");
}

fs::path sealedPointsPath(const fs::path& lit) {
  return lit.parent_path() / (lit.stem().string() + "_sealed" + lit.extension().string());
}

void writeCalculationPoints(const Building& building, const fs::path& lit) {
  std::ofstream lit_file(lit), sealed_file(sealedPointsPath(lit));
  if (!lit_file || !sealed_file) throw std::runtime_error(lit.string() + ": cannot write the points");
  for (std::ofstream* f : {&lit_file, &sealed_file}) *f << "x,y,z,nx,ny,nz\n";
  for (const Room& r : building.rooms) {
    const glm::dvec3 p = r.centre(kWorkPlaneHeight);
    (r.sealed ? sealed_file : lit_file) << formatNumber(p.x) << ',' << formatNumber(p.y) << ','
                                        << formatNumber(p.z) << ",0,1,0\n";
  }
  if (!lit_file || !sealed_file) throw std::runtime_error(lit.string() + ": cannot write the points");
}

}  // namespace rad::scenes
