#include "engine/output/false_colour.h"
#include "engine/output/grid_plan.h"
#include "engine/output/report_pictures.h"

#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

namespace rad {
namespace {

// The legend's ramp as the PNG holds it: the colour of each bar column, read back from the file.
struct LegendBar {
  int first_column = 0;
  std::vector<Rgb8> colours;
};

LegendBar readLegendBar(const RgbImage& image, int legend_top) {
  LegendBar bar;
  bar.first_column = kLegendMargin;
  const int y = legend_top + kLegendBarTop + kLegendBarHeight / 2;
  for (int x = kLegendMargin; x < image.width() - kLegendMargin; ++x) bar.colours.push_back(image.at(x, y));
  return bar;
}

// The lux a colour stands for, through the legend alone: the nearest bar column's position.
double luxFromLegend(Rgb8 c, const LegendBar& bar, const LuxScale& scale) {
  size_t best = 0;
  long best_d = -1;
  for (size_t k = 0; k < bar.colours.size(); ++k) {
    const Rgb8 b = bar.colours[k];
    const long d = (long(b.r) - c.r) * (long(b.r) - c.r) + (long(b.g) - c.g) * (long(b.g) - c.g) +
                   (long(b.b) - c.b) * (long(b.b) - c.b);
    if (best_d < 0 || d < best_d) best_d = d, best = k;
  }
  return luxAt(double(best) / double(bar.colours.size() - 1), scale);
}

// A 256 × 96 picture whose column x holds lux `field(x)`, through falseColourPicture and a PNG.
RgbImage pictureThroughPng(const std::string& name, const LuxScale& scale, const std::vector<float>& lux, int w, int h) {
  const auto path = test::freshTempDir(name) / "picture.png";
  writePng(path, falseColourPicture(w, h, lux, scale));
  return readPng(path);
}

// The tolerance of a reading, in ramp positions: a legend column is 1 / 207 of the bar at this
// width (256 − 2 × 24 pixels); two columns allow for neighbours that share a colour byte for byte.
constexpr double kColumns = 2.0;

void expectReadsBack(const LuxScale& scale, const std::string& name) {
  const int w = 256, h = 96;
  std::vector<float> lux(size_t(w) * h);
  const auto known = [&](int x) { return luxAt((x + 0.5) / w, scale); };  // lux across the picture
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) lux[size_t(y) * w + x] = float(known(x));
  const RgbImage png = pictureThroughPng(name, scale, lux, w, h);
  const LegendBar bar = readLegendBar(png, h);
  const double column = 1.0 / double(bar.colours.size() - 1);
  for (const int x : {3, 40, 101, 128, 177, 230, 252}) {
    const double want = known(x);
    const double got = luxFromLegend(png.at(x, h / 2), bar, scale);
    EXPECT_NEAR(scalePosition(got, scale), scalePosition(want, scale), kColumns * column)
        << name << " x " << x << ": " << want << " lx read back as " << got;
    // And through the palette's own inverse, to the same bound: near its dark red end the ramp
    // changes by under a byte over 0.005 of its length, so no reading is finer there.
    EXPECT_NEAR(rampPositionOf(png.at(x, h / 2)), scalePosition(want, scale), kColumns * column)
        << name << " x " << x;
  }
}

TEST(FalseColour, LinearReadsBackThroughTheLegend) { expectReadsBack({0.0, 800.0, false}, "false_colour_linear"); }

TEST(FalseColour, LogReadsBackThroughTheLegend) { expectReadsBack({2.0, 2000.0, true}, "false_colour_log"); }

TEST(FalseColour, NothingReceivingIsGrey) {
  std::vector<float> lux(64 * 8, std::nanf(""));
  const RgbImage img = falseColourPicture(64, 8, lux, {0, 1, false});
  EXPECT_EQ(img.at(10, 4), (Rgb8{128, 128, 128}));
}

TEST(FalseColour, MatchesTheViewersRamp) {
  std::ifstream in(test::sourceDir() / "viewer" / "false_colour.js");
  std::stringstream text;
  text << in.rdbuf();
  const std::string js = text.str();
  int k = 0;
  for (const char* name : {"RED", "GREEN", "BLUE"}) {
    std::smatch m;
    ASSERT_TRUE(std::regex_search(js, m, std::regex(std::string("const ") + name + R"( = \[([^\]]*)\])"))) << name;
    std::stringstream numbers(m[1].str());
    std::vector<double> values;
    for (std::string item; std::getline(numbers, item, ',');) values.push_back(std::stod(item));
    ASSERT_EQ(values.size(), 6u) << name;
    for (int i = 0; i < 6; ++i) EXPECT_EQ(values[i], kTurboCoefficients[k][i]) << name << " c" << i;
    ++k;
  }
}

TEST(FalseColour, TicksAreRound) {
  EXPECT_EQ(legendTicks({0, 1000, false}), (std::vector<double>{0, 200, 400, 600, 800, 1000}));
  EXPECT_EQ(legendTicks({1, 1000, true}), (std::vector<double>{1, 10, 100, 1000}));
  const auto few = legendTicks({10, 500, true});
  EXPECT_EQ(few.front(), 10);
  EXPECT_EQ(few.back(), 500);
  EXPECT_EQ(formatLux(1500.0), "1500");
  EXPECT_EQ(formatLux(2.0), "2");
  EXPECT_EQ(formatLux(0.5), "0.5");
}

TEST(FalseColour, ScalesAreTheViewers) {
  std::vector<float> lux;
  for (int k = 1; k <= 1000; ++k) lux.push_back(float(k));
  lux.push_back(0.0f);
  const LuxScales s = luxScales(lux);
  EXPECT_EQ(s.linear.min, 0.0);
  EXPECT_EQ(s.linear.max, 996.0);  // the 99.5th percentile of the lit values
  EXPECT_TRUE(s.log.log);
  EXPECT_EQ(s.log.min, 11.0);      // the 1st percentile, above 996 / 1000
}

// A grid whose lux grows along u: 100 i + 37 at point (i, j).
GridValues rampGrid() {
  GridValues g;
  g.name = "ramp";
  g.nu = 8;
  g.nv = 5;
  g.pu = 0.5;
  g.pv = 0.5;
  for (int j = 0; j < g.nv; ++j)
    for (int i = 0; i < g.nu; ++i) g.lux.push_back(100.0 * i + 37.0);
  return g;
}

TEST(GridPlan, MarchingSquaresFindTheLevel) {
  const GridValues g = rampGrid();
  const auto segments = isoluxSegments(g, 300.0);  // between i = 2 (237) and i = 3 (337)
  ASSERT_EQ(segments.size(), size_t(g.nv - 1));
  for (const auto& s : segments) {
    EXPECT_NEAR(s.i0, 2.63, 1e-12);
    EXPECT_NEAR(s.i1, 2.63, 1e-12);
    EXPECT_NEAR(std::abs(s.j1 - s.j0), 1.0, 1e-12);
  }
  // A peak in the middle: a closed ring of segments, each end on the level.
  GridValues peak;
  peak.nu = peak.nv = 9;
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 9; ++i) peak.lux.push_back(1000.0 - 100.0 * std::hypot(i - 4.0, j - 4.0));
  const auto ring = isoluxSegments(peak, 750.0);
  EXPECT_GE(ring.size(), 8u);
  const auto bilinear = [&](double i, double j) {
    const int i0 = std::min(int(i), 7), j0 = std::min(int(j), 7);
    const double fi = i - i0, fj = j - j0;
    const auto v = [&](int a, int b) { return peak.lux[size_t(b) * 9 + a]; };
    return (1 - fi) * (1 - fj) * v(i0, j0) + fi * (1 - fj) * v(i0 + 1, j0) + (1 - fi) * fj * v(i0, j0 + 1) +
           fi * fj * v(i0 + 1, j0 + 1);
  };
  for (const auto& s : ring) {
    EXPECT_NEAR(bilinear(s.i0, s.j0), 750.0, 1e-9);  // ends lie on lattice edges, where this is linear
    EXPECT_NEAR(bilinear(s.i1, s.j1), 750.0, 1e-9);
  }
}

TEST(GridPlan, CellsReadBackThroughTheLegend) {
  const GridValues g = rampGrid();
  const GridPlan plan = drawGridPlan(g);
  EXPECT_EQ(plan.scale.max, 1000.0);  // the round step above 737
  const auto path = test::freshTempDir("grid_plan_png") / "ramp.png";
  writePng(path, plan.image);
  const RgbImage png = readPng(path);
  const LegendBar bar = readLegendBar(png, plan.legend_top);
  const double column = 1.0 / double(bar.colours.size() - 1);
  for (int i = 0; i < g.nu; ++i) {
    // Row 0, a quarter cell before the point: off the isolux lines and their labels (mid-plan);
    // the plan interpolates linearly between the points (the cell centres).
    const int x = int(plan.x0 + (i + 0.25) * plan.cell_u_px), y = int(plan.y0 + 0.5 * plan.cell_v_px);
    const double want = i == 0 ? g.lux[0] : 0.75 * g.lux[size_t(i)] + 0.25 * g.lux[size_t(i) - 1];
    const double got = luxFromLegend(png.at(x, y), bar, plan.scale);
    EXPECT_NEAR(got, want, kColumns * column * plan.scale.max) << "point " << i;
  }
  // Isolux lines at the legend's ticks (200 lx steps): 400 lx runs between i = 3 (337) and
  // i = 4 (437), at i = 3.63; dark pixels there, on the first row of points.
  EXPECT_EQ(legendTicks(plan.scale), (std::vector<double>{0, 200, 400, 600, 800, 1000}));
  const double x400 = plan.x0 + (3 + 0.63 + 0.5) * plan.cell_u_px;
  const int y = int(plan.y0 + 0.5 * plan.cell_v_px);
  bool dark = false;
  for (int dx = -1; dx <= 1; ++dx) dark = dark || png.at(int(x400) + dx, y) == (Rgb8{0, 0, 0});
  EXPECT_TRUE(dark) << "no 400 lx line where it should run";
}

TEST(GridPlan, OutlineWidensThePlan) {
  GridValues g = rampGrid();
  const int without = drawGridPlan(g).image.height();
  g.outline = {{-0.75, 0, -0.75}, {4.0, 0, -0.75}, {4.0, 0, 2.75}, {-0.75, 0, 2.75}};
  const GridPlan plan = drawGridPlan(g);
  EXPECT_GT(plan.image.height() - legendHeight(), without - legendHeight());
  // The outline's corner (-0.75, -0.75) is the drawn extent's top left, a margin in: black.
  EXPECT_EQ(plan.image.at(24, 24), (Rgb8{0, 0, 0}));
}

TEST(GridPlan, RefusesAGridOfTheWrongSize) {
  const nlohmann::json grid = {{"name", "bad"}, {"nu", 3}, {"nv", 2}, {"lux", {1, 2, 3}}};
  EXPECT_THROW(gridValues(grid, nlohmann::json::object()), std::runtime_error);
}

TEST(GridPlan, PictureNamesStayInTheGridsFolder) {
  EXPECT_EQ(gridPictureFile("Work plane 1"), "grids/Work_plane_1.png");
  EXPECT_EQ(gridPictureFile("../../etc/passwd"), "grids/_.._.._etc_passwd.png");
  EXPECT_EQ(gridPictureFile(""), "grids/_.png");
}

}  // namespace
}  // namespace rad
