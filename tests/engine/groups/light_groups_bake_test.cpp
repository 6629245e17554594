// Light groups through a whole bake of the classroom, its four luminaires split into two rows
// (materials circuit_0 and circuit_1, tests/scenes/classroom_circuits.h): the rows' answers add up to the all-on bake at the 400 work-plane
// points of the Radiance reference and in the grids' statistics, the lightmap pages add up, and the mix
// 0.3 A + 1.0 B equals a bake of the scene with row A dimmed to 30%.
#include "engine/bake.h"
#include "engine/output/exr_pages.h"
#include "tests/engine/gltf_validator.h"
#include "tests/scenes/classroom_circuits.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <numeric>
#include <sstream>

namespace rad {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<IlluminancePoint> radiancePoints() {
  std::ifstream in(test::testData() / "references/classroom_work_plane_radiance_ab6.csv");
  std::string line;
  std::getline(in, line);
  std::vector<IlluminancePoint> points;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream row(line);
    IlluminancePoint p;
    row >> p.position.x >> p.position.y >> p.position.z >> p.normal.x >> p.normal.y >> p.normal.z;
    if (row) points.push_back(p);
  }
  return points;
}

struct Difference {
  double mean = 0.0, median = 0.0, worst = 0.0;
};

// ours / reference − 1, point by point.
Difference differenceOf(const std::vector<double>& ours, const std::vector<double>& reference) {
  std::vector<double> d;
  double sum = 0.0;
  for (size_t i = 0; i < ours.size(); ++i) {
    d.push_back(std::abs(ours[i] / reference[i] - 1.0));
    sum += ours[i] / reference[i] - 1.0;
  }
  std::sort(d.begin(), d.end());
  return {sum / static_cast<double>(d.size()), d[d.size() / 2], d.back()};
}

std::vector<double> greenOf(const fs::path& exr) {
  const LightmapImage image = readExr(exr);
  std::vector<double> g;
  for (size_t i = 1; i < image.rgb.size(); i += 3) g.push_back(image.rgb[i]);
  return g;
}

const json& groupNamed(const json& groups, const std::string& name) {
  for (const json& g : groups)
    if (g.at("name") == name) return g;
  throw std::runtime_error("no light group " + name);
}

TEST(LightGroupsBake, RowsAddUpToTheAllOnBakeAndAMixEqualsADimmedBake) {
  const fs::path dir = test::freshTempDir("light_groups_bake");
  const std::vector<IlluminancePoint> points = radiancePoints();
  ASSERT_EQ(points.size(), 400u);
  BakeOptions grouped;
  grouped.light_groups.groups = {{"A", {scenes::classroomCircuit(0)}}, {"B", {scenes::classroomCircuit(1)}}};
  grouped.light_groups.scenes = {{"evening", {{"A", 0.3}, {"B", 1.0}}}};
  bake(scenes::writeClassroomCircuits(dir / "rows.glb", {1.0, 1.0}), dir / "rows", grouped, points);
  bake(scenes::writeClassroomCircuits(dir / "dimmed.glb", {0.3, 1.0}), dir / "dimmed", BakeOptions{}, points);

  const auto all = illuminanceFromBake(dir / "rows", points);
  const auto a = illuminanceFromBake(dir / "rows", points, QueryScope::seen, {{"A", 1.0}});
  const auto b = illuminanceFromBake(dir / "rows", points, QueryScope::seen, {{"B", 1.0}});
  const auto sum = illuminanceFromBake(dir / "rows", points, QueryScope::seen, {{"A", 1.0}, {"B", 1.0}});
  const auto mix = illuminanceFromBake(dir / "rows", points, QueryScope::seen, {{"A", 0.3}, {"B", 1.0}});
  const auto dimmed = illuminanceFromBake(dir / "dimmed", points);
  // Each row alone gives about half the room's light: the all-on store is the all-on bake's.
  for (const auto* row : {&a, &b}) {
    const double share = std::accumulate(row->begin(), row->end(), 0.0) / std::accumulate(all.begin(), all.end(), 0.0);
    EXPECT_GT(share, 0.35);
    EXPECT_LT(share, 0.65);
  }
  // Measured: A + B against all-on mean +0.04%, median 0.03%, worst 0.17%; the mix against the
  // dimmed bake (its own mesh) +0.05%, 0.05%, 0.83%.
  const Difference linear = differenceOf(sum, all), dimming = differenceOf(mix, dimmed);
  std::cout << "[ light groups ] A + B / all-on - 1: mean " << linear.mean << ", median |d| " << linear.median
            << ", worst " << linear.worst << "; 0.3 A + B / dimmed bake - 1: mean " << dimming.mean << ", median |d| "
            << dimming.median << ", worst " << dimming.worst << "\n";
  EXPECT_LT(std::abs(linear.mean), 5e-3);
  EXPECT_LT(linear.median, 5e-3);
  EXPECT_LT(linear.worst, 1e-2);
  EXPECT_LT(std::abs(dimming.mean), 5e-3);
  EXPECT_LT(dimming.median, 5e-3);
  EXPECT_LT(dimming.worst, 2e-2);

  // The rows' lightmap pages, on the all-on atlas, add up to its page: a mix with both weights 1
  // in an engine is the all-on lightmap.
  const fs::path rows = dir / "rows";
  const auto page_a = greenOf(rows / lightmapPageUri(0, "A")), page_b = greenOf(rows / lightmapPageUri(0, "B"));
  const auto page = greenOf(rows / lightmapPageUri(0));
  ASSERT_EQ(page_a.size(), page.size());
  double worst_texel = 0.0;
  for (size_t i = 0; i < page.size(); ++i)
    worst_texel = std::max(worst_texel, std::abs(page_a[i] + page_b[i] - page[i]) / std::max(page[i], 1e-3));
  EXPECT_LT(worst_texel, 1e-5);
  // Each row's page carries its own light: A's texels are not B's.
  const double lit_a = std::accumulate(page_a.begin(), page_a.end(), 0.0), lit_b = std::accumulate(page_b.begin(), page_b.end(), 0.0);
  EXPECT_GT(lit_a, 0.3 * (lit_a + lit_b));
  EXPECT_GT(lit_b, 0.3 * (lit_a + lit_b));

  // report.json: each group's grids; the rows' work-plane means add up to the all-on one.
  json report;
  std::ifstream(rows / "report.json") >> report;
  const json& groups = report.at("light_groups");
  ASSERT_EQ(groups.size(), 2u);
  const auto mean_of = [](const json& lighting) { return lighting.at("grids").at(0).at("stats").at("E_mean").get<double>(); };
  const double e_all = mean_of(report.at("lighting"));
  const double e_rows = mean_of(groupNamed(groups, "A").at("lighting")) + mean_of(groupNamed(groups, "B").at("lighting"));
  EXPECT_NEAR(e_rows / e_all, 1.0, 5e-3);
  // The light scene's grid reads as the bake with row A dimmed (its own mesh and solve), and its
  // U0 too (a per-point mix, not a mix of the statistics).
  json dimmed_report;
  std::ifstream(dir / "dimmed" / "report.json") >> dimmed_report;
  const json& evening = report.at("light_scenes").at(0);
  EXPECT_EQ(evening.at("name"), "evening");
  const json& evening_stats = evening.at("grids").at(0).at("stats");
  const json& dimmed_stats = dimmed_report.at("lighting").at("grids").at(0).at("stats");
  EXPECT_NEAR(evening_stats.at("E_mean").get<double>() / dimmed_stats.at("E_mean").get<double>(), 1.0, 5e-3);
  EXPECT_NEAR(evening_stats.at("U0").get<double>(), dimmed_stats.at("U0").get<double>(), 5e-3);
  EXPECT_EQ(groupNamed(groups, "A").at("members"), json::array({scenes::classroomCircuit(0)}));
  EXPECT_EQ(groupNamed(groups, "A").at("emissive_polygons"), 2);
  EXPECT_TRUE(fs::exists(rows / groupNamed(groups, "B").at("store").get<std::string>()));

  // scene.glb names each group's pages in RADIOSITY_lightmap, as textures a loader finds.
  tinygltf::TinyGLTF gltf;
  tinygltf::Model model;
  std::string err, warn;
  ASSERT_TRUE(gltf.LoadBinaryFromFile(&model, &err, &warn, (rows / "scene.glb").string())) << err;
  const tinygltf::Value& ext = model.extensions.at("RADIOSITY_lightmap");
  ASSERT_TRUE(ext.Has("groups"));
  const tinygltf::Value& listed = ext.Get("groups");
  ASSERT_EQ(listed.ArrayLen(), 2u);
  for (size_t g = 0; g < 2; ++g) {
    const std::string name = listed.Get(int(g)).Get("name").Get<std::string>();
    const tinygltf::Value& first = listed.Get(int(g)).Get("pages").Get(0);
    EXPECT_EQ(first.Get("hdr").Get<std::string>(), lightmapPageUri(0, name));
    const int texture = first.Get("encoded").Get("texture").GetNumberAsInt();
    ASSERT_LT(static_cast<size_t>(texture), model.textures.size());
    EXPECT_TRUE(fs::exists(rows / model.images.at(model.textures[texture].source).uri));
  }

  // The glb with the groups' pages stays valid (0 errors, 0 warnings): the validator, where the
  // tests' npm tools are installed (CI installs them).
  if (test::validatorNodePath() || test::onCi()) {
    const json validation = test::validate(rows / "scene.glb");
    ASSERT_TRUE(validation.is_object());
    EXPECT_EQ(validation["issues"]["numErrors"], 0) << validation["issues"]["messages"].dump(2);
    EXPECT_EQ(validation["issues"]["numWarnings"], 0) << validation["issues"]["messages"].dump(2);
  }

  // A group the bake does not have is named, with the ones it has.
  try {
    illuminanceFromBake(rows, points, QueryScope::seen, {{"C", 1.0}});
    FAIL() << "C is not a group of the bake";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no light group 'C' (the bake's groups: A, B)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rad
