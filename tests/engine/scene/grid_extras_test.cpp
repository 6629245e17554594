// Calculation grids placed by glTF nodes: extras.radiosity.grid on a node whose local unit
// square, under its world transform, is the grid's rectangle; bad values refused naming the file,
// the node and the key.
#include "engine/scene/gltf_import.h"
#include "tests/engine/gltf_builder.h"

#include <gtest/gtest.h>

#include <string>

namespace rad {
namespace {

using test::GltfBuilder;
using test::json;

json floorQuad(GltfBuilder& b) {
  const std::vector<float> p = {0, 0, 0, 0, 0, 6, 8, 0, 6, 8, 0, 0};
  return {{"attributes", {{"POSITION", b.floats(p, "VEC3")}}}, {"indices", b.indices({0, 1, 2, 0, 2, 3})}};
}

std::string refusal(const std::filesystem::path& path) {
  try {
    loadGltf(path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "loaded " << path;
  return {};
}

void expectNear(const Vec3& a, const Vec3& b) {
  EXPECT_NEAR(a.x, b.x, 1e-9);
  EXPECT_NEAR(a.y, b.y, 1e-9);
  EXPECT_NEAR(a.z, b.z, 1e-9);
}

TEST(GridExtras, AnEmptyNodesUnitSquareUnderItsTransformIsTheGrid) {
  GltfBuilder b;
  const int room = b.node({{"name", "Office"}, {"mesh", b.mesh({floorQuad(b)})},
                           {"extras", {{"radiosity", {{"room", "Office 2.14"}}}}}});
  // A 2 m × 3 m desk grid at (1, 0.75, 1), and a 4 m × 2.5 m vertical grid on the wall z = 0
  // facing +Z, under a parent moved 0.5 m along x.
  b.child(room, {{"name", "desk"},
                 {"translation", {1.0, 0.75, 1.0}},
                 {"scale", {2.0, 1.0, 3.0}},
                 {"extras", {{"radiosity", {{"grid", {{"spacing_m", 0.5}, {"task_area", true}}}}}}}});
  const int moved = b.child(room, {{"name", "shift"}, {"translation", {0.5, 0.0, 0.0}}});
  b.child(moved, {{"name", "board"},
                  {"translation", {1.0, 0.5, 0.0}},
                  {"scale", {4.0, 2.5, 1.0}},
                  {"extras", {{"radiosity", {{"grid", {{"name", "whiteboard"}, {"kind", "vertical"}, {"room", "Hall"}}}}}}}});
  const Scene scene = loadGltf(b.write("grid_extras"));
  ASSERT_EQ(scene.grids.size(), 2u);
  const UserGrid& desk = scene.grids[0];
  EXPECT_EQ(desk.name, "desk") << "the node's name when the grid has none";
  EXPECT_EQ(desk.source, "gltf");
  EXPECT_EQ(desk.kind, GridKind::horizontal);
  expectNear(desk.origin, {1.0, 0.75, 1.0});
  expectNear(desk.u, {2.0, 0.0, 0.0});
  expectNear(desk.v, {0.0, 0.0, 3.0});
  EXPECT_EQ(desk.spacing_u, 0.5);
  EXPECT_TRUE(desk.task_area);
  EXPECT_EQ(desk.room, "Office 2.14") << "the region's room when the grid names none";
  const UserGrid& board = scene.grids[1];
  EXPECT_EQ(board.kind, GridKind::vertical);
  expectNear(board.origin, {1.5, 0.5, 0.0});
  expectNear(board.u, {4.0, 0.0, 0.0});
  expectNear(board.v, {0.0, 2.5, 0.0});
  EXPECT_EQ(board.room, "Hall");
}

TEST(GridExtras, BadGridsAreRefusedNamingTheNodeAndTheKey) {
  const auto refused = [](const json& grid, const std::string& name) {
    GltfBuilder b;
    b.node({{"name", "Floor"}, {"mesh", b.mesh({floorQuad(b)})}});
    b.node({{"name", "desk"}, {"extras", {{"radiosity", {{"grid", grid}}}}}});
    const auto path = b.write(name);
    return std::make_pair(path.string(), refusal(path));
  };
  {
    const auto [file, message] = refused({{"origin", {0, 0, 0}}}, "grid_extras_origin");
    EXPECT_EQ(message, file + ": nodes[1] 'desk'.extras.radiosity.grid.origin: set by the node's transform (its local unit square), not given");
  }
  {
    const auto [file, message] = refused({{"spacing_m", -1}}, "grid_extras_spacing");
    EXPECT_EQ(message.rfind(file + ": nodes[1] 'desk'.extras.radiosity.grid.spacing_m: must be positive", 0), 0u) << message;
  }
  {
    const auto [file, message] = refused({{"kind", "diagonal"}}, "grid_extras_kind");
    EXPECT_NE(message.find("'desk'.extras.radiosity.grid.kind: must be \"horizontal\", \"vertical\" or \"cylindrical\""),
              std::string::npos) << message;
  }
  {
    const auto [file, message] = refused({{"colour", "red"}}, "grid_extras_unknown");
    EXPECT_NE(message.find("'desk'.extras.radiosity.grid.colour: unknown key"), std::string::npos) << message;
  }
  {
    // A node tilted 30° about x: its unit square is not horizontal.
    GltfBuilder b;
    b.node({{"name", "Floor"}, {"mesh", b.mesh({floorQuad(b)})}});
    b.node({{"name", "tilted"}, {"rotation", {0.2588190451, 0.0, 0.0, 0.9659258263}},
            {"extras", {{"radiosity", {{"grid", {{"spacing_m", 1.0}}}}}}}});
    const auto message = refusal(b.write("grid_extras_tilted"));
    EXPECT_NE(message.find("'tilted'.extras.radiosity.grid.u: a horizontal grid's sides must be horizontal"), std::string::npos)
        << message;
  }
}

}  // namespace
}  // namespace rad
