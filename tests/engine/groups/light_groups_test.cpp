// Light groups resolved against a scene built in code: each source in one group, the rest in
// "default", members that name nothing and sources named twice refused; a group's scene lights
// its own sources only, on the same polygons.
#include "engine/core/types.h"
#include "engine/scene/light_groups.h"
#include "engine/scene/luminaire.h"
#include "tests/engine/scene_fixtures.h"

#include <gtest/gtest.h>

namespace rad {
namespace {

struct GroupedRoom {
  Scene scene;
  std::vector<Polygon> polygons;
};

// A closed room, two point lights on named nodes, two emissive panels on the ceiling (materials
// "panel_a" and "panel_b"), a third panel of panel_a's material, and the sky.
GroupedRoom groupedRoom() {
  GroupedRoom r;
  Scene& s = r.scene;
  test::addClosedBox(s, {0, 0, 0}, {6, 3, 4}, test::addMaterial(s, 0.5));
  const uint32_t a = test::addMaterial(s, 0.5, 100.0), b = test::addMaterial(s, 0.5, 200.0);
  s.materials[a].name = "panel_a";
  s.materials[b].name = "panel_b";
  const auto panel = [&](double x, uint32_t m) {
    test::addQuad(s, {x, 2.99, 1.0}, {x + 1.0, 2.99, 1.0}, {x + 1.0, 2.99, 2.0}, {x, 2.99, 2.0}, m);
  };
  panel(0.5, a);
  panel(2.5, b);
  panel(4.5, a);
  for (const char* name : {"lamp_1", "lamp_2"}) {
    s.nodes.push_back({std::string("node_of_") + name, Mat4(1.0)});
    PunctualLight l = test::pointLight({3, 2, 2}, 50.0);
    l.name = name;
    l.node = static_cast<int>(s.nodes.size()) - 1;
    s.lights.push_back(l);
  }
  s.sky = overcastSky(10000.0);
  r.polygons = mergeCoplanarTriangles(s, MergeOptions{});
  return r;
}

std::vector<uint32_t> emissivePolygons(const GroupedRoom& r, const std::string& material) {
  std::vector<uint32_t> out;
  for (uint32_t p = 0; p < r.polygons.size(); ++p)
    if (r.scene.materials[r.polygons[p].material].name == material) out.push_back(p);
  return out;
}

const LightGroup& named(const std::vector<LightGroup>& groups, const std::string& name) {
  for (const LightGroup& g : groups)
    if (g.name == name) return g;
  throw std::runtime_error("no group " + name);
}

TEST(LightGroups, EverySourceInOneGroupAndTheRestInDefault) {
  const GroupedRoom r = groupedRoom();
  LightGroupOptions o;
  o.groups = {{"front", {"lamp_1", "panel_a"}}, {"daylight", {"sky"}}, {"back", {"node_of_lamp_2"}}};
  const auto groups = resolveLightGroups(r.scene, r.polygons, o, "room.gltf");
  ASSERT_EQ(groups.size(), 4u);  // the three named and "default" (panel_b)
  EXPECT_EQ(named(groups, "front").lights, std::vector<uint32_t>{0});
  EXPECT_EQ(named(groups, "front").polygons, emissivePolygons(r, "panel_a"));
  EXPECT_EQ(named(groups, "front").polygons.size(), 2u);
  EXPECT_TRUE(named(groups, "daylight").sky);
  EXPECT_TRUE(named(groups, "daylight").lights.empty());
  EXPECT_EQ(named(groups, "back").lights, std::vector<uint32_t>{1});
  EXPECT_EQ(named(groups, kDefaultLightGroup).polygons, emissivePolygons(r, "panel_b"));
  EXPECT_FALSE(named(groups, kDefaultLightGroup).sky);
}

TEST(LightGroups, NoDefaultGroupWhenTheNamedOnesTakeEverything) {
  const GroupedRoom r = groupedRoom();
  LightGroupOptions o;
  o.groups = {{"all", {"lamp_1", "lamp_2", "panel_a", "panel_b", "sky"}}};
  EXPECT_EQ(resolveLightGroups(r.scene, r.polygons, o, "room.gltf").size(), 1u);
}

TEST(LightGroups, AMemberThatNamesNothingIsRefusedWithTheGroupAndTheName) {
  const GroupedRoom r = groupedRoom();
  LightGroupOptions o;
  o.groups = {{"front", {"lamp_1", "lamp_9"}}};
  try {
    resolveLightGroups(r.scene, r.polygons, o, "room.gltf");
    FAIL() << "lamp_9 names nothing";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "room.gltf: light_groups.front: 'lamp_9' names no light, light node or emissive material of the scene");
  }
}

TEST(LightGroups, ASourceInTwoGroupsIsRefused) {
  const GroupedRoom r = groupedRoom();
  LightGroupOptions o;
  o.groups = {{"a", {"lamp_1"}}, {"b", {"node_of_lamp_1"}}};
  try {
    resolveLightGroups(r.scene, r.polygons, o, "room.gltf");
    FAIL() << "lamp_1 is in two groups";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "room.gltf: light_groups.b: light 'lamp_1' is in group 'a' already; a source belongs to one group");
  }
}

TEST(LightGroups, TheSkyWithoutASkyIsRefused) {
  GroupedRoom r = groupedRoom();
  r.scene.sky.reset();
  LightGroupOptions o;
  o.groups = {{"daylight", {"sky"}}};
  EXPECT_THROW(resolveLightGroups(r.scene, r.polygons, o, "room.gltf"), InputError);
}

TEST(LightGroups, ExtrasGroupsTakeTheNodesCircuits) {
  GroupedRoom r = groupedRoom();
  r.scene.lights[0].group = "circuit_1";
  r.scene.lights[1].group = "circuit_2";
  LightGroupOptions o;
  o.from_extras = true;
  const auto groups = resolveLightGroups(r.scene, r.polygons, o, "room.gltf");
  EXPECT_EQ(named(groups, "circuit_1").lights, std::vector<uint32_t>{0});
  EXPECT_EQ(named(groups, "circuit_2").lights, std::vector<uint32_t>{1});
  EXPECT_EQ(named(groups, kDefaultLightGroup).polygons.size(), 3u);  // the panels and the sky
  EXPECT_TRUE(named(groups, kDefaultLightGroup).sky);
  EXPECT_EQ(named(groups, "circuit_1").folder, "circuit_1");
}

TEST(LightGroups, AnExtrasGroupNamedLikeNoFileGetsAFolderThatIs) {
  GroupedRoom r = groupedRoom();
  r.scene.lights[0].group = "circuit A";
  r.scene.lights[1].group = "circuit/A";
  LightGroupOptions o;
  o.from_extras = true;
  const auto groups = resolveLightGroups(r.scene, r.polygons, o, "room.gltf");
  EXPECT_EQ(named(groups, "circuit A").folder, "circuit_A");
  EXPECT_EQ(named(groups, "circuit/A").folder, "circuit_A_2");
  for (const LightGroup& g : groups) EXPECT_TRUE(isLightGroupName(g.folder)) << g.folder;
}

TEST(LightGroups, AGroupSceneLightsOnlyItsSourcesOnTheSamePolygons) {
  const GroupedRoom r = groupedRoom();
  LightGroup g;
  g.name = "one";
  g.lights = {1};
  const std::vector<uint32_t> a = emissivePolygons(r, "panel_a");
  g.polygons = {a[0]};  // one of panel_a's two polygons
  const GroupScene lit = groupScene(r.scene, r.polygons, g);
  ASSERT_EQ(lit.polygons.size(), r.polygons.size());
  EXPECT_EQ(luminance(lit.scene.lights[0].intensity), 0.0);
  EXPECT_EQ(lit.scene.lights[1].intensity, r.scene.lights[1].intensity);
  EXPECT_FALSE(lit.scene.sky);
  for (uint32_t p = 0; p < lit.polygons.size(); ++p) {
    const Material& before = r.scene.materials[r.polygons[p].material];
    const Material& after = lit.scene.materials[lit.polygons[p].material];
    EXPECT_EQ(after.reflectance, before.reflectance) << "polygon " << p;
    EXPECT_EQ(lit.polygons[p].loops, r.polygons[p].loops) << "polygon " << p;
    const bool lit_here = p == a[0];
    EXPECT_EQ(luminance(after.luminance) > 0.0, lit_here) << "polygon " << p;
  }
  EXPECT_GT(luminance(lit.scene.materials[r.polygons[a[0]].material].luminance), 0.0);
}

TEST(LightGroups, ALightSceneNamingNoGroupIsRefused) {
  const GroupedRoom r = groupedRoom();
  LightGroupOptions o;
  o.groups = {{"front", {"lamp_1"}}};
  o.scenes = {{"evening", {{"front", 0.3}, {"default", 1.0}}}};
  EXPECT_NO_THROW(resolveLightGroups(r.scene, r.polygons, o, "room.gltf")) << "default takes the rest";
  o.scenes = {{"evening", {{"back", 1.0}}}};
  try {
    resolveLightGroups(r.scene, r.polygons, o, "room.gltf");
    FAIL() << "back is no group";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "room.gltf: light_scenes.evening: no light group 'back' (the groups: front, default)");
  }
}

TEST(LightGroups, NamesAreFileNames) {
  EXPECT_TRUE(isLightGroupName("perimeter_row-2.dimmed"));
  for (const char* bad : {"", ".hidden", "../up", "a/b", "with space", "é"}) EXPECT_FALSE(isLightGroupName(bad)) << bad;
  EXPECT_FALSE(isLightGroupName(std::string(65, 'a')));
}

}  // namespace
}  // namespace rad
