#include "engine/output/report_html.h"
#include "engine/output/report_pictures.h"
#include "engine/output/validation_statement.h"

#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

namespace rad {
namespace {

using nlohmann::json;

std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

constexpr const char* kHostile = "\"><script>alert(1)</script><img src=x onerror=alert(2)>";

// The parts of a bake's report.json that report.html reads, with hostile strings where a scene
// or spec puts its own, and the constructed `lighting` of tests/data/report/lighting.json.
json hostileReport(bool with_lighting) {
  json r = {
      {"scene", {{"file", std::string("/jobs/in/") + kHostile + ".gltf"}, {"input_triangles", 36}, {"triangles", 36},
                 {"polygons", 18}, {"surfaces", 18}, {"materials", 3}, {"lights", 1}, {"photometric_lights", 1},
                 {"sky", nullptr}, {"cameras", 0}}},
      {"plan", {{"chosen", {{"solver", {{"component", "shooting"}, {"how", kHostile}}},
                            {"regions", json::array({{{"region", 1}, {"node", kHostile}}})},
                            {"interreflection", true}}},
                {"left_out", json::array({{{"what", kHostile}, {"reason", "no sky in the job spec"}}})}}},
      {"convergence", json::array({{{"t_s", 0.013}, {"residual", 1.0}, {"unshot_fraction", 1.0}},
                                   {{"t_s", 0.43125}, {"residual", 0.01}, {"unshot_fraction", 0.00973}}})},
      {"result", {{"converged", true}, {"unshot_fraction", 0.00973}, {"residual_estimate", 0.0121},
                  {"elements", 5123}, {"injected_flux_lm", 3400.125}, {"rays_cast", 123456}}},
      {"preview", {{"file", "preview.png"}, {"width", 512}, {"height", 384}}},
      {"wall_s", 1.93},
      {"warnings", json::array({kHostile})},
  };
  if (with_lighting) r["lighting"] = json::parse(readText(test::testData() / "report" / "lighting.json"));
  return r;
}

ReportPictures picturesOf(const json& report) {
  ReportPictures p;
  p.preview_falsecolour = PictureFile{"preview_falsecolour.png", "preview", {1, 1000, true}};
  if (report.contains("lighting"))
    for (const json& g : report["lighting"]["grids"])
      p.grids.push_back({gridPictureFile(g["name"]), "Grid " + g["name"].get<std::string>(), {0, 1000, false}});
  return p;
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(ReportHtml, EscapesEveryStringFromTheSceneAndSpec) {
  const json report = hostileReport(true);
  const ReportPictures pictures = picturesOf(report);
  const std::string html = reportHtml(report, pictures);
  std::string lower = html;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  EXPECT_EQ(lower.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<img src=x"), std::string::npos);
  EXPECT_EQ(html.find("<b>"), std::string::npos) << "a room name's markup came through";
  EXPECT_EQ(html.find("<co>"), std::string::npos);
  EXPECT_NE(html.find("&quot;&gt;&lt;script&gt;alert(1)&lt;/script&gt;&lt;img src=x onerror=alert(2)&gt;"), std::string::npos);
  EXPECT_NE(html.find("Task &lt;img src=x onerror=alert(1)&gt;"), std::string::npos);
  EXPECT_NE(html.find("Desk &quot;A&quot; &amp; &lt;co&gt;"), std::string::npos);
  EXPECT_NE(html.find("LED panel 600 x 600 &#39;&lt;/td&gt;&#39;"), std::string::npos);
  // The only elements that load anything are the pictures the report names: the grids, the
  // preview, its false colour and the convergence plot.
  EXPECT_EQ(count(html, "<img "), pictures.grids.size() + 3);
  EXPECT_EQ(count(html, "src=\""), pictures.grids.size() + 3);
  EXPECT_EQ(count(lower, "http:") + count(lower, "https:") + count(lower, "url("), 0u) << "no external URL";
}

TEST(ReportHtml, EscapeCoversTheFiveCharacters) {
  EXPECT_EQ(htmlEscape("a&b<c>d\"e'f"), "a&amp;b&lt;c&gt;d&quot;e&#39;f");
  EXPECT_EQ(htmlEscape("plain"), "plain");
}

TEST(ReportHtml, EveryTableNumberIsReportJsons) {
  const json report = hostileReport(true);
  const std::string html = reportHtml(report, picturesOf(report));
  const std::regex cell(R"re(data-pointer="([^"]*)" data-value="([^"]*)"(?: data-decimals="(\d+)")?>([^<]*)<)re");
  std::map<std::string, int> seen;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), cell); it != std::sregex_iterator(); ++it) {
    const std::string pointer = (*it)[1], value = (*it)[2], shown = (*it)[4];
    const json& at = report.at(json::json_pointer(pointer));
    EXPECT_EQ(at.dump(), value) << pointer;
    if ((*it)[3].matched) {
      const int decimals = std::stoi((*it)[3]);
      EXPECT_NEAR(std::stod(shown), at.get<double>(), 0.5 * std::pow(10.0, -decimals) + 1e-12) << pointer << " shows " << shown;
    }
    ++seen[pointer];
  }
  // Each grid's statistics are in the grid table, the task area's also in its own.
  for (int g = 0; g < 4; ++g)
    for (const char* key : {"E_mean", "E_min", "E_max", "U0", "Emin_Emax"})
      EXPECT_GE(seen["/lighting/grids/" + std::to_string(g) + "/stats/" + key], 1) << g << " " << key;
  EXPECT_EQ(seen["/lighting/grids/1/stats/E_mean"], 2);
  EXPECT_EQ(seen["/lighting/grids/0/daylight_factor/mean_percent"], 1);
  EXPECT_EQ(seen["/lighting/rooms/0/wall_mean_lux"], 1);
  EXPECT_EQ(seen["/lighting/luminaires/1/luminaire_lumens"], 1);
  EXPECT_EQ(seen["/result/unshot_fraction"], 1);
}

TEST(ReportHtml, LightGroupsAndScenesAreTabledFromReportJson) {
  json report = hostileReport(true);
  const json stats = {{"E_mean", 273.4}, {"E_min", 66.5}, {"E_max", 523.8}, {"U0", 0.243}, {"Emin_Emax", 0.127}};
  const json lighting = {{"grids", json::array({{{"name", kHostile}, {"stats", stats}}})}};
  report["light_groups"] = json::array({{{"name", "A"}, {"members", json::array({kHostile})}, {"lights", 2},
                                         {"emissive_polygons", 0}, {"sky", false}, {"shots", 352}, {"solve_s", 9.72},
                                         {"lighting", lighting}},
                                        {{"name", "default"}, {"members", json::array()}, {"lights", 0},
                                         {"emissive_polygons", 4}, {"sky", true}, {"shots", 114}, {"solve_s", 5.29},
                                         {"lighting", lighting}}});
  report["light_scenes"] = json::array({{{"name", "presentation"}, {"weights", {{"A", 0.3}, {"default", 1.0}}},
                                         {"grids", lighting["grids"]}}});
  const std::string html = reportHtml(report, picturesOf(report));
  EXPECT_NE(html.find("<section id=\"light-groups\">"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_NE(html.find("(every source no other group names)"), std::string::npos);
  EXPECT_NE(html.find("scene presentation (A × 0.30, default × 1.00)"), std::string::npos);
  const std::regex cell(R"re(data-pointer="([^"]*)" data-value="([^"]*)")re");
  std::map<std::string, int> seen;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), cell); it != std::sregex_iterator(); ++it) {
    EXPECT_EQ(report.at(json::json_pointer((*it)[1])).dump(), (*it)[2]) << (*it)[1];
    ++seen[(*it)[1]];
  }
  EXPECT_EQ(seen["/light_groups/0/shots"], 1);
  EXPECT_EQ(seen["/light_groups/1/emissive_polygons"], 1);
  EXPECT_EQ(seen["/light_groups/1/lighting/grids/0/stats/E_mean"], 1);
  EXPECT_EQ(seen["/light_scenes/0/grids/0/stats/U0"], 1);
  // A bake without groups has no such section.
  EXPECT_EQ(reportHtml(hostileReport(true), picturesOf(report)).find("light-groups"), std::string::npos);
}

TEST(ReportHtml, WithoutLightingSaysSo) {
  const json report = hostileReport(false);
  const std::string html = reportHtml(report, picturesOf(report));
  EXPECT_NE(html.find("has no <code>lighting</code> section"), std::string::npos);
  EXPECT_EQ(html.find("class=\"grids\""), std::string::npos);
  EXPECT_NE(html.find("CIE 171:2006"), std::string::npos);
  EXPECT_NE(html.find("src=\"convergence.svg\""), std::string::npos);
  EXPECT_NE(html.find("Left out, and why"), std::string::npos);
}

TEST(ReportHtml, GridPlansAreWrittenUnderPlainNames) {
  const auto dir = test::freshTempDir("report_grid_plans");
  const json report = hostileReport(true);
  const std::vector<PictureFile> files = writeGridPlans(report, dir);
  ASSERT_EQ(files.size(), 4u);
  EXPECT_EQ(files[1].file, "grids/Task__img_src_x_onerror_alert_1__.png");
  for (const PictureFile& f : files) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / f.file)) << f.file;
    const RgbImage img = readPng(dir / f.file);
    EXPECT_GT(img.width(), 400);
  }
  EXPECT_TRUE(writeGridPlans(hostileReport(false), dir / "none").empty());
}

// The validation table compiled into report.html against docs/validation.md's CIE 171 table:
// per case, its number of points and the largest |error| printed there.
TEST(ValidationStatement, MatchesDocs) {
  std::istringstream doc(readText(test::sourceDir() / "docs" / "validation.md"));
  bool in_section = false;
  std::string current;
  std::map<std::string, std::pair<int, double>> table;  // case → points, worst |error| %
  for (std::string line; std::getline(doc, line);) {
    if (line.starts_with("## ")) in_section = line.find("CIE 171:2006") != std::string::npos;
    if (!in_section || !line.starts_with("|") || line.starts_with("|---") || line.starts_with("| case")) continue;
    std::vector<std::string> cells;
    std::stringstream row(line.substr(1));
    for (std::string c; std::getline(row, c, '|');) cells.push_back(c);
    ASSERT_GE(cells.size(), 6u) << line;
    const size_t start = cells[0].find_first_not_of(' ');
    if (start != std::string::npos) current = cells[0].substr(start, cells[0].find(' ', start) - start);
    auto& [points, worst] = table[current];
    ++points;
    const std::string error = cells[4];
    if (error.find('%') != std::string::npos) worst = std::max(worst, std::abs(std::stod(error)));
  }
  ASSERT_EQ(table.size(), validationCases().size());
  for (const ValidationCase& c : validationCases()) {
    ASSERT_TRUE(table.contains(std::string(c.id))) << c.id;
    EXPECT_EQ(table[std::string(c.id)].first, c.points) << c.id;
    EXPECT_NEAR(table[std::string(c.id)].second, c.worst_error_percent, 1e-9) << c.id;
  }
}

}  // namespace
}  // namespace rad
