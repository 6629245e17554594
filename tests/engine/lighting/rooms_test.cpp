// engine/lighting/rooms: rooms found on the plan, and the work planes laid over them.
#include "engine/lighting/rooms.h"

#include "engine/lighting/grid_layout.h"
#include "tests/engine/scene_fixtures.h"

#include <gtest/gtest.h>

namespace rad {
namespace {

using test::addMaterial;
using test::addQuad;

// Horizontal rectangles on the plan [x0, x1] × [z0, z1] at height y, facing up or down.
void addFloor(Scene& s, double x0, double z0, double x1, double z1, double y, uint32_t m) {
  addQuad(s, {x0, y, z0}, {x0, y, z1}, {x1, y, z1}, {x1, y, z0}, m);
}
void addCeiling(Scene& s, double x0, double z0, double x1, double z1, double y, uint32_t m) {
  addQuad(s, {x0, y, z0}, {x1, y, z0}, {x1, y, z1}, {x0, y, z1}, m);
}
// A vertical quad over the plan's segment p → q from y0 to y1.
void addWall(Scene& s, Vec2 p, Vec2 q, double y0, double y1, uint32_t m) {
  addQuad(s, {p.x, y0, p.y}, {q.x, y0, q.y}, {q.x, y1, q.y}, {p.x, y1, p.y}, m);
}

std::vector<Room> roomsOf(const Scene& s) { return findRooms(s, mergeCoplanarTriangles(s)); }

// An L: [0, 6] × [0, 3] and [0, 3] × [3, 6], 3 m high.
Scene lShapedRoom() {
  Scene s;
  const uint32_t m = addMaterial(s, 0.5);
  addFloor(s, 0, 0, 6, 3, 0, m);
  addFloor(s, 0, 3, 3, 6, 0, m);
  addCeiling(s, 0, 0, 6, 3, 3, m);
  addCeiling(s, 0, 3, 3, 6, 3, m);
  const Vec2 outline[] = {{0, 0}, {6, 0}, {6, 3}, {3, 3}, {3, 6}, {0, 6}};
  for (int k = 0; k < 6; ++k) addWall(s, outline[k], outline[(k + 1) % 6], 0, 3, m);
  return s;
}

TEST(Rooms, AnLShapedFloorIsOneRoomOfItsArea) {
  const std::vector<Room> rooms = roomsOf(lShapedRoom());
  ASSERT_EQ(rooms.size(), 1u);
  EXPECT_NEAR(rooms[0].floor_area_m2, 27.0, 1e-6);
  EXPECT_NEAR(rooms[0].floor_y, 0.0, 1e-9);
  EXPECT_TRUE(rooms[0].contains(1.0, 5.0));
  EXPECT_FALSE(rooms[0].contains(5.0, 5.0));  // the notch
  EXPECT_NEAR(rooms[0].ceiling_y[0], 3.0, 1e-9);
  // Where the cells meet the walls: every spot 1 cm inside the outline, facing in.
  EXPECT_GT(rooms[0].walls.size(), 200u);
  for (const WallSpot& w : rooms[0].walls) {
    const Vec3 in = w.point + 0.02 * w.inward, out = w.point - 0.02 * w.inward;
    EXPECT_TRUE(rooms[0].contains(in.x, in.z)) << in.x << " " << in.z;
    EXPECT_FALSE(rooms[0].contains(out.x, out.z)) << out.x << " " << out.z;
  }
}

TEST(Rooms, TheLsWorkPlaneLeavesHalfAMetreAlongEveryWall) {
  const std::vector<Room> rooms = roomsOf(lShapedRoom());
  ASSERT_EQ(rooms.size(), 1u);
  const std::optional<CalcGrid> g = workPlaneGrid(rooms[0], 0.8, 0.5);
  ASSERT_TRUE(g);
  // The calculation area [0.5, 5.5]²: d = 5 m, p = 0.616 m, 9 × 9 cells.
  EXPECT_EQ(g->nu, 9);
  EXPECT_EQ(g->nv, 9);
  EXPECT_NEAR(g->origin.x, 0.5, 1e-9);
  EXPECT_NEAR(g->origin.y, 0.8, 1e-9);
  size_t inside = 0;
  for (int j = 0; j < g->nv; ++j)
    for (int i = 0; i < g->nu; ++i) {
      const Vec3 x = g->point(i, j);
      // Half a metre from the notch's walls x = 3 (for z > 3) and z = 3 (for x > 3).
      const bool clear = x.x < 2.5 || x.z < 2.5;
      EXPECT_EQ(g->inside[static_cast<size_t>(j * g->nu + i)] != 0, clear) << x.x << " " << x.z;
      inside += clear;
    }
  EXPECT_EQ(g->insideCount(), inside);
}

// Two 4 × 4 m rooms side by side, the wall between them at x = 4 with a door (z 1.5 to 2.5,
// 2.1 m high) and, when `lintel`, the wall above the door.
Scene twoRooms(bool lintel) {
  Scene s;
  const uint32_t m = addMaterial(s, 0.5);
  addFloor(s, 0, 0, 8, 4, 0, m);
  addCeiling(s, 0, 0, 8, 4, 3, m);
  const Vec2 outline[] = {{0, 0}, {8, 0}, {8, 4}, {0, 4}};
  for (int k = 0; k < 4; ++k) addWall(s, outline[k], outline[(k + 1) % 4], 0, 3, m);
  addWall(s, {4, 0}, {4, 1.5}, 0, 3, m);
  addWall(s, {4, 2.5}, {4, 4}, 0, 3, m);
  if (lintel) addWall(s, {4, 1.5}, {4, 2.5}, 2.1, 3, m);
  // A desk in the first room: its top is furniture, not a floor.
  addFloor(s, 1, 1, 2.5, 1.8, 0.75, m);
  addCeiling(s, 1, 1, 2.5, 1.8, 0.72, m);
  return s;
}

TEST(Rooms, AWallWithADoorSeparatesTwoRooms) {
  const std::vector<Room> rooms = roomsOf(twoRooms(true));
  ASSERT_EQ(rooms.size(), 2u);
  EXPECT_NEAR(rooms[0].floor_area_m2, 16.0, 1e-6);
  EXPECT_NEAR(rooms[1].floor_area_m2, 16.0, 1e-6);
  EXPECT_TRUE(rooms[0].contains(1.5, 1.4));  // under the desk: still the floor
  EXPECT_NE(roomAt(rooms, {1.0, 0.8, 1.0}), roomAt(rooms, {6.0, 0.8, 1.0}));
}

TEST(Rooms, ADoorwayAsHighAsTheCeilingJoinsThem) {
  EXPECT_EQ(roomsOf(twoRooms(false)).size(), 1u);
}

TEST(Rooms, FloorsNamedByTheirNodeAreThatRoom) {
  Scene s = twoRooms(false);
  s.regions.push_back(Region{});
  s.regions.back().room = "office";
  for (size_t t = 0; t < 2; ++t) s.triangles[t].region = 1;  // the whole floor
  const std::vector<Room> rooms = roomsOf(s);
  ASSERT_EQ(rooms.size(), 1u);
  EXPECT_EQ(rooms[0].name, "office");
  EXPECT_TRUE(rooms[0].named);
  EXPECT_NEAR(rooms[0].floor_area_m2, 32.0, 1e-6);
}

TEST(Rooms, AnOpenTerraceIsNoRoom) {
  Scene s;
  const uint32_t m = addMaterial(s, 0.5);
  addFloor(s, 0, 0, 5, 5, 0, m);
  EXPECT_TRUE(roomsOf(s).empty());
}

}  // namespace
}  // namespace rad
