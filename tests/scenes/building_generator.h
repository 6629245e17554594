#pragma once
// A synthetic office building for the scale and leak tests: floors of rooms, each room its own
// closed shell (floor, ceiling, four walls facing in), doors and windows cut as holes, rotated
// desks and chairs, IES ceiling luminaires (EXT_lights_ies), and sealed rooms with no opening
// and no light. Deterministic: the same spec gives the same bytes.
#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rad::scenes {

struct BuildingSpec {
  uint64_t seed = 1;
  size_t target_triangles = 10000;  // the layout lands within ±10% of it
  std::filesystem::path ies;        // embedded in the glb; empty: the shared mgf_luminar.ies
  double room_width = 6.0;          // interior, along x
  double room_depth = 4.0;          // interior, along z
  double room_height = 3.0;         // interior, along y (glTF is Y-up)
  double wall_gap = 0.2;            // between the shells of neighbouring rooms
  double slab = 0.3;                // between a ceiling and the floor above
  int sealed_one_in = 10;           // this fraction of each floor's rooms is sealed, at least 1
  double door_probability = 0.6;    // per wall shared by two lit rooms
};

// An axis-aligned opening in a wall, in the wall's own (u along the wall, v up) metres.
struct Opening {
  double u0 = 0.0, u1 = 0.0, v0 = 0.0, v1 = 0.0;
};

// A desk with its chair, on the floor of a room: centre (room-local x, z) and turn about +y.
struct Workstation {
  double x = 0.0, z = 0.0, angle = 0.0;
};

// Walls of a room by the side they stand on: -x, +x, -z, +z.
enum Side { kMinusX = 0, kPlusX = 1, kMinusZ = 2, kPlusZ = 3 };

struct Room {
  int floor = 0, ix = 0, iz = 0;
  glm::dvec3 origin{0.0};  // world position of the interior's (min x, floor y, min z) corner
  glm::dvec3 size{0.0};    // interior: width (x), height (y), depth (z)
  bool sealed = false;
  std::vector<Opening> openings[4];      // by Side
  bool door_reveal[4] = {};              // this room carries the door's lining on that side
  std::vector<Workstation> workstations;
  std::vector<glm::dvec3> luminaires;    // room-local positions
  std::string name() const;
  glm::dvec3 centre(double height) const;  // world, at `height` above the floor
};

struct Building {
  BuildingSpec spec;
  int floors = 0, rooms_x = 0, rooms_z = 0;
  std::vector<Room> rooms;  // floor-major, then z, then x
  size_t triangles = 0;     // what the glb holds
  size_t luminaires = 0;
  size_t sealed_rooms = 0;
  size_t doors = 0, windows = 0, workstations = 0;
};

// Lays the building out for the spec (no file written).
Building planBuilding(const BuildingSpec& spec);

// Writes the building as one glb (the IES profile embedded by bufferView); throws
// std::runtime_error when a file cannot be read or written.
void writeBuildingGlb(const Building& building, const std::filesystem::path& out);

// Calculation points (x,y,z,nx,ny,nz) at the work plane (0.8 m) in each room's centre, facing
// up: lit rooms into `lit`, sealed rooms into `<lit stem>_sealed.csv` beside it.
void writeCalculationPoints(const Building& building, const std::filesystem::path& lit);
std::filesystem::path sealedPointsPath(const std::filesystem::path& lit);

inline constexpr double kWorkPlaneHeight = 0.8;

}  // namespace rad::scenes
