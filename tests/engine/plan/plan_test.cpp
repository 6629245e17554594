// engine/plan: each omission on a scene made to trigger it, asserting the reason report.json
// gives and the effect on the bake; and a region's finer tolerance refining only there.
#include "engine/bake.h"
#include "engine/plan/bake_plan.h"
#include "engine/scene/gltf_import.h"
#include "engine/scene/polygon.h"
#include "engine/mesh/hierarchy.h"
#include "engine/solver/shooting_solver.h"
#include "engine/plan/spectral_plan.h"
#include "engine/visibility/embree_scene.h"
#include "storage/memory_store.h"
#include "tests/engine/gltf_builder.h"
#include "tests/engine/scene_fixtures.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <fstream>
#include <map>
#include <string>

namespace rad {
namespace {

using test::GltfBuilder;
using test::json;
namespace fs = std::filesystem;

// A quad a-b-c-d, counter-clockwise seen from its front.
json quad(GltfBuilder& b, const std::array<Vec3, 4>& corners, int material) {
  std::vector<float> p;
  for (const auto& c : corners) p.insert(p.end(), {float(c.x), float(c.y), float(c.z)});
  return {{"attributes", {{"POSITION", b.floats(p, "VEC3")}}}, {"indices", b.indices({0, 1, 2, 0, 2, 3})}, {"material", material}};
}

// A floor x in [x0, x1], z in [-1, 1] at y = 0, facing +Y.
json floorQuad(GltfBuilder& b, double x0, double x1, int material) {
  return quad(b, {Vec3(x0, 0, -1), Vec3(x0, 0, 1), Vec3(x1, 0, 1), Vec3(x1, 0, -1)}, material);
}

void setMaterials(GltfBuilder& b, const std::vector<double>& reflectances, bool double_sided = false) {
  json materials = json::array();
  for (const double r : reflectances)
    materials.push_back({{"pbrMetallicRoughness", {{"baseColorFactor", {r, r, r, 1.0}}, {"metallicFactor", 0.0}}},
                         {"doubleSided", double_sided}});
  b.doc()["materials"] = materials;
}

// Point lights (name, candela, position), each under its own root node.
void addPointLights(GltfBuilder& b, const std::vector<std::tuple<std::string, double, Vec3>>& lights) {
  json defs = json::array();
  for (size_t i = 0; i < lights.size(); ++i) {
    const auto& [name, candela, at] = lights[i];
    defs.push_back({{"name", name}, {"type", "point"}, {"intensity", candela}});
    b.node({{"translation", {at.x, at.y, at.z}}, {"extensions", {{"KHR_lights_punctual", {{"light", i}}}}}});
  }
  b.doc()["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc()["extensions"] = {{"KHR_lights_punctual", {{"lights", defs}}}};
}

BakeOptions quickOptions() {
  BakeOptions o;
  o.passes = 1;
  o.link_rays = 256;
  o.threads = 2;
  return o;
}

json bakeReport(const fs::path& scene, const fs::path& out, const BakeOptions& options) {
  bake(scene, out, options);
  std::ifstream in(out / "report.json");
  return json::parse(in);
}

// The left_out entry whose `what` contains `what`; null when there is none.
json omission(const json& report, const std::string& what) {
  for (const auto& o : report["plan"]["left_out"])
    if (o["what"].get<std::string>().find(what) != std::string::npos) return o;
  return nullptr;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Imported, merged, planned and solved as bake() does, keeping what the solver borrows alive.
struct PlannedSolve {
  Scene scene;
  std::vector<Polygon> polygons;
  std::unique_ptr<EmbreeScene> vis;
  storage::MemoryStore store;
  std::unique_ptr<ShootingSolver> solver;
  BakePlan plan;
  SolveStats stats;
};

std::unique_ptr<PlannedSolve> planAndSolve(const fs::path& path, BakeOptions options) {
  auto s = std::make_unique<PlannedSolve>();
  s->scene = loadGltf(path);
  s->polygons = mergeCoplanarTriangles(s->scene);
  s->vis = std::make_unique<EmbreeScene>(s->scene, s->polygons);
  s->plan = planBake(s->scene, s->polygons, options, spectral::planSpectra(s->scene, options));
  applyPlan(s->plan, s->scene, options);
  s->solver = std::make_unique<ShootingSolver>(s->scene, s->polygons, *s->vis, s->store, options);
  s->stats = s->solver->solve();
  return s;
}

// Mean over [x0, x1] × [z0, z1] of a point light's illuminance on the floor y = 0:
// E = I h / (h² + r²)^(3/2), integrated by the midpoint rule (an independent computation).
double meanPointLightLux(double candela, const Vec3& light, double x0, double x1, double z0, double z1) {
  constexpr int n = 64;
  double sum = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = x0 + (i + 0.5) / n * (x1 - x0), z = z0 + (j + 0.5) / n * (z1 - z0);
      const double h = light.y, r2 = (x - light.x) * (x - light.x) + (z - light.z) * (z - light.z);
      sum += candela * h / std::pow(h * h + r2, 1.5);
    }
  return sum / (n * n);
}

TEST(Plan, AllBlackSceneSkipsShootingAndItsDirectLightFollowsTheInverseSquareLaw) {
  GltfBuilder b;
  setMaterials(b, {0.0});
  b.node({{"name", "Floor"}, {"mesh", b.mesh({floorQuad(b, -1, 1, 0)})}});
  const Vec3 lamp(0.3, 1.5, -0.2);
  const double candela = 100.0;
  addPointLights(b, {{"Lamp", candela, lamp}});
  const fs::path path = b.write("plan_all_black");

  const json report = bakeReport(path, path.parent_path() / "out", quickOptions());
  const json skipped = omission(report, "interreflection phase");
  ASSERT_FALSE(skipped.is_null()) << report["plan"].dump(2);
  EXPECT_TRUE(contains(skipped["reason"], "every reflectance is zero")) << skipped;
  EXPECT_FALSE(report["plan"]["chosen"]["interreflection"].get<bool>());
  EXPECT_EQ(report["result"]["shots"], 0);

  const auto solved = planAndSolve(path, quickOptions());
  EXPECT_EQ(solved->stats.shots, 0u);
  const Solution& solution = solved->solver->solution();
  ASSERT_EQ(solution.surfaces.size(), 1u);
  const Frame& frame = solved->polygons[solution.surfaces[0].polygon].frame;
  size_t leaves = 0;
  for (const Element& e : solution.hierarchies[0].elements) {
    if (!e.isLeaf()) continue;
    ++leaves;
    const Vec3 a = frame.point(e.s0, e.t0), c = frame.point(e.s1, e.t1);
    const double expected = meanPointLightLux(candela, lamp, std::min(a.x, c.x), std::max(a.x, c.x),
                                              std::min(a.z, c.z), std::max(a.z, c.z));
    EXPECT_NEAR(luminance(e.irradiance), expected, 0.01 * expected) << "leaf [" << e.s0 << ", " << e.s1 << "]";
    EXPECT_DOUBLE_EQ(luminance(e.radiosity), 0.0) << "a black floor reflects nothing";
  }
  EXPECT_GT(leaves, 4u) << "the oracle refined under the lamp";
}

TEST(Plan, ABlackSceneWithAnEmitterShootsEachEmitterOnce) {
  // Zero reflectance but an emissive ceiling: shooting is the emitter's direct light, so it stays;
  // the emitter shoots once and no receiver has anything to shoot back.
  Scene scene;
  const uint32_t black = test::addMaterial(scene, 0.0);
  const uint32_t glowing = test::addMaterial(scene, 0.0, 10.0);
  test::addQuad(scene, Vec3(-1, 0, -1), Vec3(-1, 0, 1), Vec3(1, 0, 1), Vec3(1, 0, -1), black);    // floor, +Y
  test::addQuad(scene, Vec3(-1, 1, -1), Vec3(1, 1, -1), Vec3(1, 1, 1), Vec3(-1, 1, 1), glowing);  // ceiling, −Y
  const auto polygons = mergeCoplanarTriangles(scene);
  BakeOptions options = quickOptions();
  const BakePlan plan = planBake(scene, polygons, options, spectral::planSpectra(scene, options));
  EXPECT_TRUE(plan.interreflection);
  const auto kept = std::find_if(plan.left_out.begin(), plan.left_out.end(),
                                 [](const Omission& o) { return o.what == "interreflection"; });
  ASSERT_NE(kept, plan.left_out.end());
  EXPECT_TRUE(contains(kept->reason, "shot from the emitters once")) << kept->reason;
  applyPlan(plan, scene, options);
  EXPECT_TRUE(options.interreflection);
  storage::MemoryStore store;
  const EmbreeScene vis(scene, polygons);
  ShootingSolver solver(scene, polygons, vis, store, options);
  EXPECT_EQ(solver.solve().shots, 1u);
}

TEST(Plan, ALuminaireThatReachesNothingIsDroppedByName) {
  GltfBuilder b;
  setMaterials(b, {0.5});
  b.node({{"name", "Floor"}, {"mesh", b.mesh({floorQuad(b, -1, 1, 0)})}});
  // Under the single-sided floor: its only surface faces away from the light.
  addPointLights(b, {{"Above", 50.0, Vec3(0, 1.5, 0)}, {"Under", 80.0, Vec3(0, -1, 0)}});
  const fs::path path = b.write("plan_luminaire_away");

  const json report = bakeReport(path, path.parent_path() / "out", quickOptions());
  const json dropped = omission(report, "luminaires");
  ASSERT_FALSE(dropped.is_null()) << report["plan"].dump(2);
  EXPECT_TRUE(contains(dropped["what"], "'Under'")) << dropped;
  EXPECT_FALSE(contains(dropped["what"], "'Above'")) << dropped;
  EXPECT_TRUE(contains(dropped["reason"], "reach no surface")) << dropped;
  EXPECT_EQ(report["scene"]["lights"], 2);
  EXPECT_EQ(report["scene"]["lights_culled"], 1);

  const auto solved = planAndSolve(path, quickOptions());
  ASSERT_EQ(solved->scene.lights.size(), 1u) << "the solve sees only the luminaire that reaches something";
  EXPECT_EQ(solved->scene.lights[0].name, "Above");
  EXPECT_EQ(solved->stats.direct_light_pairs, 1u);
}

TEST(Plan, ALightBehindADoubleSidedSurfaceIsKept) {
  // The same geometry in code: double-sided, the floor's back faces the light below.
  for (const bool double_sided : {false, true}) {
    Scene scene;
    const uint32_t m = test::addMaterial(scene, 0.5, 0.0, double_sided);
    test::addQuad(scene, Vec3(-1, 0, -1), Vec3(-1, 0, 1), Vec3(1, 0, 1), Vec3(1, 0, -1), m);
    const auto polygons = mergeCoplanarTriangles(scene);
    EXPECT_EQ(lightReachesAnySurface(test::pointLight(Vec3(0, -1, 0), 10.0), scene, polygons), double_sided);
    EXPECT_TRUE(lightReachesAnySurface(test::pointLight(Vec3(0, 1, 0), 10.0), scene, polygons));
  }
}

// A floor and a wall behind it (z = -1, facing +Z), the wall's node with `wall_extras`.
fs::path floorAndWall(const std::string& test, const json& wall_extras) {
  GltfBuilder b;
  setMaterials(b, {0.5});
  b.node({{"name", "Floor"}, {"mesh", b.mesh({floorQuad(b, -1, 1, 0)})}});
  b.node({{"name", "Wall"},
          {"mesh", b.mesh({quad(b, {Vec3(-1, 0, -1), Vec3(1, 0, -1), Vec3(1, 1, -1), Vec3(-1, 1, -1)}, 0)})},
          {"extras", wall_extras}});
  addPointLights(b, {{"Lamp", 50.0, Vec3(0, 1.5, 0)}});
  return b.write(test);
}

tinygltf::Model readGlb(const fs::path& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  EXPECT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path.string())) << err;
  return model;
}

const tinygltf::Mesh& meshOfNode(const tinygltf::Model& model, const std::string& name) {
  for (const auto& node : model.nodes)
    if (node.name == name && node.mesh >= 0) return model.meshes.at(static_cast<size_t>(node.mesh));
  throw std::runtime_error("no node " + name + " with a mesh");
}

TEST(Plan, ABakeFalseRegionGetsNoLightmapAndTheRestIsUnchanged) {
  BakeOptions options = quickOptions();
  options.texel_size = 0.0625;
  const fs::path plain = floorAndWall("plan_bake_true", json::object());
  const fs::path unbaked = floorAndWall("plan_bake_false", {{"radiosity", {{"bake", false}}}});
  const json with_wall = bakeReport(plain, plain.parent_path() / "out", options);
  const json without_wall = bakeReport(unbaked, unbaked.parent_path() / "out", options);

  const json skipped = omission(without_wall, "lightmaps of 1 polygons");
  ASSERT_FALSE(skipped.is_null()) << without_wall["plan"].dump(2);
  EXPECT_TRUE(contains(skipped["what"], "'Wall'")) << skipped;
  EXPECT_TRUE(contains(skipped["reason"], "\"bake\": false")) << skipped;
  EXPECT_TRUE(omission(with_wall, "lightmaps of").is_null());
  EXPECT_EQ(without_wall["plan"]["chosen"]["regions"][0]["node"], "Wall");

  // The wall's chart is gone and nothing else changed: the texels missing are those of a chart
  // over the wall polygon's frame at the fixed texel size.
  const Scene scene = loadGltf(plain);
  const auto polygons = mergeCoplanarTriangles(scene);
  ASSERT_EQ(polygons.size(), 2u);
  const Polygon& wall = std::abs(polygons[0].normal.z) > 0.5 ? polygons[0] : polygons[1];
  const auto texels = [&](const Vec3& edge) { return static_cast<size_t>(std::ceil(glm::length(edge) / options.texel_size - 1e-9)); };
  EXPECT_EQ(with_wall["lightmaps"]["texels"].get<size_t>() - without_wall["lightmaps"]["texels"].get<size_t>(),
            texels(wall.frame.u) * texels(wall.frame.v));
  EXPECT_EQ(with_wall["result"]["elements"], without_wall["result"]["elements"]) << "the wall still takes part in the solve";
  EXPECT_EQ(with_wall["result"]["shots"], without_wall["result"]["shots"]);
  EXPECT_DOUBLE_EQ(with_wall["result"]["injected_flux_lm"].get<double>(),
                   without_wall["result"]["injected_flux_lm"].get<double>());

  const tinygltf::Model glb = readGlb(unbaked.parent_path() / "out" / "scene.glb");
  for (const auto& prim : meshOfNode(glb, "Wall").primitives) {
    EXPECT_EQ(prim.attributes.count("TEXCOORD_1"), 0u) << "no lightmap UVs on the unbaked wall";
    EXPECT_FALSE(prim.extras.Has("lightmap"));
  }
  for (const auto& prim : meshOfNode(glb, "Floor").primitives) {
    EXPECT_EQ(prim.attributes.count("TEXCOORD_1"), 1u);
    EXPECT_TRUE(prim.extras.Has("lightmap"));
  }
}

TEST(Plan, EmbreeVisibilityLeavesTheVoxelGridOut) {
  const fs::path path = floorAndWall("plan_voxel_grid", json::object());
  const json report = bakeReport(path, path.parent_path() / "out", quickOptions());
  const json grid = omission(report, "voxel grid");
  ASSERT_FALSE(grid.is_null()) << report["plan"].dump(2);
  EXPECT_TRUE(contains(grid["reason"], "'embree'")) << grid;
  EXPECT_FALSE(report["plan"]["chosen"]["voxel_grid"].get<bool>());
  EXPECT_EQ(report["plan"]["chosen"]["visibility"]["type"], "embree");

  BakeOptions o;
  EXPECT_FALSE(needsVoxelGrid(o));
  for (const VisibilityKind grid_user : {VisibilityKind::voxel, VisibilityKind::hybrid}) {
    o.visibility = grid_user;
    EXPECT_TRUE(needsVoxelGrid(o));
  }
}

TEST(Plan, ChosenComponentsCarryTheirParameters) {
  const fs::path path = floorAndWall("plan_chosen", json::object());
  BakeOptions options = quickOptions();
  options.oracle_tolerance = 1e-3;
  options.residual = 0.05;
  const json chosen = bakeReport(path, path.parent_path() / "out", options)["plan"]["chosen"];
  EXPECT_EQ(chosen["oracle"]["type"], "transfer_error");
  EXPECT_DOUBLE_EQ(chosen["oracle"]["parameters"]["tolerance"].get<double>(), 1e-3);
  EXPECT_DOUBLE_EQ(chosen["solver"]["parameters"]["residual"].get<double>(), 0.05);
  EXPECT_TRUE(chosen["solver"]["parameters"]["time_limit_s"].is_null()) << "no limit is null, not infinity";
  EXPECT_EQ(chosen["links"]["parameters"]["link_rays"], 256);
  EXPECT_EQ(chosen["basis"]["type"], "haar");
}

// Elements on the surfaces of the polygons under glTF node `node`.
size_t elementsUnder(const PlannedSolve& s, int node) {
  size_t n = 0;
  const Solution& solution = s.solver->solution();
  for (uint32_t i = 0; i < solution.surfaces.size(); ++i) {
    const Polygon& p = s.polygons[solution.surfaces[i].polygon];
    if (s.scene.primitives[s.scene.triangles[p.triangles.front()].source].node == node)
      n += solution.hierarchies[i].elements.size();
  }
  return n;
}

TEST(Plan, ATenTimesFinerRegionToleranceRefinesThereAndNowhereElse) {
  BakeOptions options = quickOptions();
  options.oracle_tolerance = 2e-3;
  const auto scene = [&](const std::string& test, const json& fine_extras) {
    GltfBuilder b;
    setMaterials(b, {0.5});
    // Two floors with a gap (so they stay two polygons), the lamp above the gap.
    b.node({{"name", "Fine"}, {"mesh", b.mesh({floorQuad(b, -2.1, -0.1, 0)})}, {"extras", fine_extras}});
    b.node({{"name", "Coarse"}, {"mesh", b.mesh({floorQuad(b, 0.1, 2.1, 0)})}});
    addPointLights(b, {{"Lamp", 50.0, Vec3(0, 1.0, 0)}});
    return b.write(test);
  };
  const auto baseline = planAndSolve(scene("plan_tolerance_base", json::object()), options);
  const auto finer = planAndSolve(scene("plan_tolerance_fine", {{"radiosity", {{"tolerance", options.oracle_tolerance / 10}}}}),
                                  options);
  const size_t fine_before = elementsUnder(*baseline, 0), fine_after = elementsUnder(*finer, 0);
  const size_t coarse_before = elementsUnder(*baseline, 1), coarse_after = elementsUnder(*finer, 1);
  EXPECT_GT(fine_after, fine_before + fine_before / 2) << "a 10x finer tolerance refines the region";
  EXPECT_EQ(coarse_after, coarse_before) << "the other floor is refined as before";
  EXPECT_GT(coarse_before, 1u) << "the test scene refines at all";
}

}  // namespace
}  // namespace rad
