// engine/lighting/lighting_report: report.json's "lighting" object and the grids' CSV files, on
// two lit rooms solved in code.
#include "engine/lighting/lighting_report.h"

#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solved_scene.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace rad {
namespace {

using nlohmann::json;
using test::addMaterial;
using test::addQuad;

// Two 4 × 4 × 3 m rooms (x 0–4 and 4–8) with a lamp under each ceiling.
Scene twoLitRooms() {
  Scene s;
  const uint32_t m = addMaterial(s, 0.5);
  auto floor = [&](double x0, double x1) { addQuad(s, {x0, 0, 0}, {x0, 0, 4}, {x1, 0, 4}, {x1, 0, 0}, m); };
  auto ceiling = [&](double x0, double x1) { addQuad(s, {x0, 3, 0}, {x1, 3, 0}, {x1, 3, 4}, {x0, 3, 4}, m); };
  auto wall = [&](Vec2 p, Vec2 q) { addQuad(s, {p.x, 0, p.y}, {q.x, 0, q.y}, {q.x, 3, q.y}, {p.x, 3, p.y}, m); };
  floor(0, 4);
  floor(4, 8);
  ceiling(0, 4);
  ceiling(4, 8);
  const Vec2 outline[] = {{0, 0}, {8, 0}, {8, 4}, {0, 4}};
  for (int k = 0; k < 4; ++k) wall(outline[k], outline[(k + 1) % 4]);
  wall({4, 0}, {4, 4});
  s.lights.push_back(test::pointLight({2, 2.5, 2}, 300.0));
  s.lights.push_back(test::pointLight({6, 2.5, 2}, 300.0));
  return s;
}

bool allFinite(const json& j) {
  if (j.is_number()) return std::isfinite(j.get<double>());
  if (j.is_array() || j.is_object())
    for (const auto& x : j)
      if (!allFinite(x)) return false;
  return true;
}

TEST(LightingReport, GridsRoomsAndScheduleOfTwoRooms) {
  // A coarse solve: what is checked here is the report's shape and its arithmetic, not the light.
  BakeOptions coarse;
  coarse.residual = 0.1;
  coarse.oracle_tolerance = 5e-3;
  const auto solved = test::solveScene(twoLitRooms(), coarse);
  LightingOptions options;
  options.maintenance_factor = 0.8;
  UserGrid desk;
  desk.name = "desk";
  desk.origin = {1.0, 0.75, 1.0};
  desk.u = {1.2, 0.0, 0.0};
  desk.v = {0.0, 0.0, 0.8};
  desk.task_area = true;
  options.grids.push_back(desk);
  // A glTF node's grid of the same name (gltf_grids.cpp) comes after the spec's, numbered.
  UserGrid placed = desk;
  placed.task_area = false;
  placed.source = "gltf";
  solved->scene.grids.push_back(placed);
  const auto dir = test::freshTempDir("lighting_report_two_rooms");
  const json l = lightingResults(solved->scene, solved->polygons, *solved->vis, solved->solver->solution(), options, dir);
  ASSERT_TRUE(allFinite(l));
  EXPECT_EQ(l["maintenance_factor"], 0.8);
  ASSERT_EQ(l["rooms"].size(), 2u);
  EXPECT_NEAR(l["rooms"][0]["floor_area_m2"].get<double>(), 16.0, 1e-6);
  ASSERT_EQ(l["grids"].size(), 5u);  // two work planes, the desk and its surrounding band, the node's
  const json& plane = l["grids"][0];
  EXPECT_EQ(plane["name"], "room 1 work plane");
  EXPECT_EQ(plane["room"], "room 1");
  EXPECT_EQ(plane["kind"], "horizontal");
  EXPECT_EQ(plane["source"], "automatic");
  EXPECT_EQ(plane["height_m"], 0.8);
  // 3 × 3 m after the band: p(3) = 0.43 m, 7 × 7 cells.
  EXPECT_EQ(plane["nu"], 7);
  EXPECT_EQ(plane["nv"], 7);
  EXPECT_EQ(plane["lux"].size(), 49u);
  double sum = 0.0, lo = 1e300;
  for (const auto& e : plane["lux"]) {
    sum += e.get<double>();
    lo = std::min(lo, e.get<double>());
  }
  EXPECT_NEAR(plane["stats"]["E_mean"].get<double>(), sum / 49.0, 1e-9);
  EXPECT_NEAR(plane["stats"]["U0"].get<double>(), lo / (sum / 49.0), 1e-9);
  // Direct light alone under the lamp (1.7 m below, maintained) is a floor for its value.
  EXPECT_GT(plane["stats"]["E_max"].get<double>(), 0.8 * 300.0 / (1.7 * 1.7));
  EXPECT_EQ(l["grids"][2]["name"], "desk");
  EXPECT_EQ(l["grids"][2]["room"], "room 1");
  EXPECT_NEAR(l["grids"][2]["height_m"].get<double>(), 0.75, 1e-9);
  EXPECT_EQ(l["grids"][3]["name"], "desk surrounding");
  ASSERT_EQ(l["task_areas"].size(), 1u);
  EXPECT_EQ(l["task_areas"][0]["surrounding_grid"], "desk surrounding");
  // The surrounding band leaves the desk's own points out: null there.
  size_t nulls = 0;
  for (const auto& e : l["grids"][3]["lux"]) nulls += e.is_null();
  EXPECT_GT(nulls, 0u);
  EXPECT_GT(l["rooms"][0]["wall_mean_lux"].get<double>(), 0.0);
  EXPECT_GT(l["rooms"][0]["ceiling_mean_lux"].get<double>(), 0.0);
  EXPECT_EQ(l["rooms"][0]["grids"], json({"room 1 work plane", "desk", "desk surrounding", "desk (2)"}));
  EXPECT_EQ(l["grids"][4]["name"], "desk (2)");
  EXPECT_EQ(l["grids"][4]["source"], "gltf");
  ASSERT_EQ(l["luminaires"].size(), 1u);
  EXPECT_EQ(l["luminaires"][0]["count"], 2);
  EXPECT_NEAR(l["luminaires"][0]["luminaire_lumens"].get<double>(), 4.0 * std::numbers::pi * 300.0, 1e-6);
  EXPECT_FALSE(l.contains("daylight") && !l["daylight"].is_null());
  EXPECT_FALSE(plane.contains("daylight_factor"));
  // The CSV: one row per point computed, lux maintained.
  std::ifstream csv(dir / plane["csv"].get<std::string>());
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "x,y,z,lux");
  size_t rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 49u);
}

}  // namespace
}  // namespace rad
