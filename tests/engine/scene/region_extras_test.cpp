// Region parameters from glTF node extras {"radiosity": {...}}: inherited down the node tree,
// nearer nodes overriding; bad keys and values refused naming the file, the node and the key;
// polygons never span two regions.
#include "engine/components.h"
#include "engine/scene/gltf_import.h"
#include "engine/scene/polygon.h"
#include "tests/engine/gltf_builder.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace rad {
namespace {

using test::GltfBuilder;
using test::json;

// A unit floor quad at x in [x0, x0 + 1], z in [0, 1], y = 0, facing +Y.
json floorQuad(GltfBuilder& b, float x0) {
  const std::vector<float> p = {x0, 0, 0, x0, 0, 1, x0 + 1, 0, 1, x0 + 1, 0, 0};
  return {{"attributes", {{"POSITION", b.floats(p, "VEC3")}}}, {"indices", b.indices({0, 1, 2, 0, 2, 3})}};
}

json radiosityExtras(json params) { return {{"radiosity", std::move(params)}}; }

// The region of the triangles of the primitive under `node`.
const Region& regionOfNode(const Scene& scene, int node) {
  for (const auto& prim : scene.primitives)
    if (prim.node == node) return scene.regions.at(scene.triangles.at(prim.first_triangle).region);
  ADD_FAILURE() << "no primitive under node " << node;
  return scene.regions.front();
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

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(RegionExtras, NearerNodesOverrideWhatTheyInherit) {
  GltfBuilder b;
  const int parent = b.node({{"name", "Parent"}, {"mesh", b.mesh({floorQuad(b, 0)})},
                             {"extras", radiosityExtras({{"tolerance", 0.002}, {"bake", false}})}});
  const int child = b.child(parent, {{"name", "Child"}, {"mesh", b.mesh({floorQuad(b, 2)})},
                                     {"extras", radiosityExtras({{"tolerance", 0.01}, {"basis", "haar"}})}});
  const int grandchild = b.child(child, {{"name", "Grandchild"}, {"mesh", b.mesh({floorQuad(b, 4)})},
                                         {"extras", radiosityExtras({{"bake", true}})}});
  const int plain_child = b.child(parent, {{"name", "Plain"}, {"mesh", b.mesh({floorQuad(b, 6)})},
                                           {"extras", {{"author", "someone"}}}});  // other extras are not ours
  const int outside = b.node({{"name", "Outside"}, {"mesh", b.mesh({floorQuad(b, 8)})}});
  const Scene scene = loadGltf(b.write("region_inheritance"));

  const Region& p = regionOfNode(scene, parent);
  EXPECT_EQ(p.node, "Parent");
  EXPECT_DOUBLE_EQ(p.tolerance.value_or(-1), 0.002);
  EXPECT_FALSE(p.basis.has_value());
  EXPECT_FALSE(p.bake);

  const Region& c = regionOfNode(scene, child);
  EXPECT_DOUBLE_EQ(c.tolerance.value_or(-1), 0.01) << "the child's own tolerance wins";
  EXPECT_EQ(c.basis, BasisKind::haar);
  EXPECT_FALSE(c.bake) << "bake: false comes down from the parent";

  const Region& g = regionOfNode(scene, grandchild);
  EXPECT_DOUBLE_EQ(g.tolerance.value_or(-1), 0.01) << "inherited from the child, not the parent";
  EXPECT_EQ(g.basis, BasisKind::haar);
  EXPECT_TRUE(g.bake);

  const Region& plain = regionOfNode(scene, plain_child);
  EXPECT_EQ(&plain, &p) << "a node without region extras shares its parent's region";

  const Region& o = regionOfNode(scene, outside);
  EXPECT_EQ(&o, &scene.regions.front()) << "a node outside every region gets the default";
  EXPECT_FALSE(o.tolerance.has_value());
  EXPECT_TRUE(o.bake);
}

TEST(RegionExtras, RoomAndGroupNamesAreInherited) {
  GltfBuilder b;
  const int office = b.node({{"name", "Office"}, {"mesh", b.mesh({floorQuad(b, 0)})},
                             {"extras", radiosityExtras({{"room", "Office 2.14"}, {"group", "circuit A"}})}});
  const int desk = b.child(office, {{"name", "Desk"}, {"mesh", b.mesh({floorQuad(b, 2)})},
                                    {"extras", radiosityExtras({{"group", "circuit B"}})}});
  const Scene scene = loadGltf(b.write("region_room_group"));
  EXPECT_EQ(regionOfNode(scene, office).room, "Office 2.14");
  EXPECT_EQ(regionOfNode(scene, office).group, "circuit A");
  EXPECT_EQ(regionOfNode(scene, desk).room, "Office 2.14");
  EXPECT_EQ(regionOfNode(scene, desk).group, "circuit B");
  GltfBuilder bad;
  bad.node({{"name", "Hall"}, {"mesh", bad.mesh({floorQuad(bad, 0)})}, {"extras", radiosityExtras({{"room", 3}})}});
  EXPECT_TRUE(contains(refusal(bad.write("region_room_bad")), "'Hall'.extras.radiosity.room: expected a non-empty string"));
}

TEST(RegionExtras, UnknownKeyNamesTheFileTheNodeAndTheValidKeys) {
  GltfBuilder b;
  b.node({{"name", "Wall"}, {"mesh", b.mesh({floorQuad(b, 0)})}, {"extras", radiosityExtras({{"tolerence", 0.1}})}});
  const auto path = b.write("region_unknown_key");
  const std::string message = refusal(path);
  EXPECT_TRUE(contains(message, path.string() + ": nodes[0] 'Wall'.extras.radiosity.tolerence: unknown key "
                                                "(valid: tolerance, basis, bake, texel_density, room, group, grid)"))
      << message;
  EXPECT_FALSE(contains(message, "\n"));
}

TEST(RegionExtras, BadValuesAreRefusedByKey) {
  const auto messageFor = [](const std::string& test, json params) {
    GltfBuilder b;
    const int parent = b.node({{"name", "Room"}});
    b.child(parent, {{"name", "Desk"}, {"mesh", b.mesh({floorQuad(b, 0)})}, {"extras", radiosityExtras(std::move(params))}});
    return refusal(b.write(test));
  };
  const std::string tolerance = messageFor("region_negative", {{"tolerance", -1}});
  EXPECT_TRUE(contains(tolerance, "nodes[1] 'Desk'.extras.radiosity.tolerance: must be a positive finite number"))
      << tolerance;
  const std::string bake = messageFor("region_bake_string", {{"bake", "no"}});
  EXPECT_TRUE(contains(bake, "'Desk'.extras.radiosity.bake: expected true or false")) << bake;
  const std::string basis = messageFor("region_basis_unknown", {{"basis", "legendre"}});
  EXPECT_TRUE(contains(basis, "'Desk'.extras.radiosity.basis: 'legendre' is not available (available: " +
                                  joinedNames(componentNames("basis")) + ")"))
      << basis;
}

TEST(RegionExtras, CoplanarNeighboursOfDifferentRegionsStaySeparatePolygons) {
  // One quad's two triangles, each under its own node: coplanar, adjacent, one material.
  const auto polygonsOf = [](const std::string& test, json first_extras, json second_extras) {
    GltfBuilder b;
    const std::vector<float> p = {0, 0, 0, 0, 0, 1, 1, 0, 1, 1, 0, 0};
    const int positions = b.floats(p, "VEC3");
    const json first = {{"attributes", {{"POSITION", positions}}}, {"indices", b.indices({0, 1, 2})}};
    const json second = {{"attributes", {{"POSITION", positions}}}, {"indices", b.indices({0, 2, 3})}};
    b.node({{"mesh", b.mesh({first})}, {"extras", std::move(first_extras)}});
    b.node({{"mesh", b.mesh({second})}, {"extras", std::move(second_extras)}});
    const Scene scene = loadGltf(b.write(test));
    return std::make_pair(mergeCoplanarTriangles(scene), scene);
  };
  const auto [merged, same_scene] = polygonsOf("region_same", json::object(), json::object());
  EXPECT_EQ(merged.size(), 1u) << "the merge itself joins the two triangles";

  const auto [split, scene] = polygonsOf("region_split", radiosityExtras({{"bake", false}}), json::object());
  ASSERT_EQ(split.size(), 2u);
  std::set<uint32_t> regions;
  for (const auto& polygon : split) {
    regions.insert(polygon.region);
    for (const uint32_t t : polygon.triangles) EXPECT_EQ(scene.triangles[t].region, polygon.region);
  }
  EXPECT_EQ(regions.size(), 2u) << "each polygon knows its own region";
}

}  // namespace
}  // namespace rad
