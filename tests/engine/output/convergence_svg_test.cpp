#include "engine/output/convergence_svg.h"

#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>

namespace rad {
namespace {

std::vector<std::pair<double, double>> polylinePoints(const std::string& svg) {
  const std::regex polyline("<polyline[^>]*points=\"([^\"]*)\"");
  std::smatch m;
  if (!std::regex_search(svg, m, polyline)) return {};
  std::vector<std::pair<double, double>> points;
  std::istringstream in(m[1].str());
  std::string pair;
  while (in >> pair) {
    const auto comma = pair.find(',');
    points.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
  }
  return points;
}

// The y coordinate of the label of decade 10^k ("1e-1").
double decadeLabelY(const std::string& svg, int k) {
  const std::regex label("<text class=\"ylabel\"[^>]*y=\"([-0-9.]+)\"[^>]*>1e" +
                         std::to_string(k) + "</text>");
  std::smatch m;
  return std::regex_search(svg, m, label) ? std::stod(m[1].str()) : std::nan("");
}

TEST(Svg, PlotsEverySampleOnALogAxis) {
  const std::vector<ConvergenceSample> series{{0.0, 1.0}, {0.5, 0.1}, {1.0, 1e-2}, {2.0, 1e-3}};
  const std::string svg = convergenceSvg(series);
  EXPECT_EQ(svg.find("<svg"), svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""));
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("time (s)"), std::string::npos);
  EXPECT_NE(svg.find("residual"), std::string::npos);
  const auto points = polylinePoints(svg);
  ASSERT_EQ(points.size(), 4u);
  const double y_tenth = decadeLabelY(svg, -1);
  ASSERT_TRUE(std::isfinite(y_tenth));
  EXPECT_GT(points[3].second, y_tenth);  // 1e-3 lies below 1e-1 (SVG y grows downwards)
  // Equal ratios are equal distances on a log axis.
  EXPECT_NEAR(points[0].second - points[1].second, points[1].second - points[2].second, 0.02);
  // Linear time axis.
  EXPECT_NEAR(points[2].first - points[1].first, points[1].first - points[0].first, 0.02);
  EXPECT_NEAR(points[3].first - points[2].first, 2 * (points[1].first - points[0].first), 0.02);
  for (int k = -3; k <= 0; ++k) EXPECT_TRUE(std::isfinite(decadeLabelY(svg, k))) << k;
}

TEST(Svg, SurvivesOnePointZerosAndNonFiniteValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::string one = convergenceSvg({{0.0, 0.5}});
  EXPECT_EQ(polylinePoints(one).size(), 1u);
  const std::string odd =
      convergenceSvg({{0.0, 1.0}, {nan, 0.5}, {1.0, inf}, {2.0, 0.0}, {3.0, -1.0}, {4.0, 1e-4}});
  const auto points = polylinePoints(odd);
  ASSERT_EQ(points.size(), 4u);  // the NaN time and the infinite residual are skipped
  for (const auto& [x, y] : points) {
    EXPECT_TRUE(std::isfinite(x) && std::isfinite(y));
    EXPECT_GE(y, 0.0);
    EXPECT_LE(y, 400.0);
  }
  EXPECT_EQ(odd.find("nan"), std::string::npos);
  EXPECT_EQ(odd.find("inf"), std::string::npos);
  EXPECT_NE(convergenceSvg({}).find("</svg>"), std::string::npos);
}

TEST(Svg, SeveralSeriesShareTheAxesAndAreNamed) {
  const std::vector<NamedSeries> series{{"haar <M1>", {{0.0, 1.0}, {1.0, 1e-2}}},
                                        {"quadratic", {{0.0, 0.5}, {2.0, 1e-3}, {4.0, 1e-4}}}};
  const std::string svg = convergenceSvg(series, "Error against time", "work-plane error (rms)");
  EXPECT_NE(svg.find("<title>Error against time</title>"), std::string::npos);
  EXPECT_NE(svg.find("work-plane error (rms)"), std::string::npos);
  // One polyline per series, each its own colour; names escaped in the legend.
  const std::regex polyline("<polyline[^>]*stroke=\"(#[0-9a-f]{6})\"");
  std::vector<std::string> colours;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), polyline); it != std::sregex_iterator(); ++it)
    colours.push_back((*it)[1].str());
  ASSERT_EQ(colours.size(), 2u);
  EXPECT_NE(colours[0], colours[1]);
  EXPECT_NE(svg.find(">haar &lt;M1&gt;</text>"), std::string::npos);
  EXPECT_NE(svg.find(">quadratic</text>"), std::string::npos);
  // The axes cover both: decades 1e-4 … 1e0.
  for (int k = -4; k <= 0; ++k) EXPECT_TRUE(std::isfinite(decadeLabelY(svg, k))) << k;
}

TEST(Svg, WritesTheFile) {
  const auto path = test::freshTempDir("svg") / "convergence.svg";
  writeConvergenceSvg({{0.0, 1.0}, {1.0, 0.01}}, path);
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, convergenceSvg({{0.0, 1.0}, {1.0, 0.01}}));
  EXPECT_THROW(writeConvergenceSvg({}, "/nonexistent/dir/c.svg"), std::runtime_error);
}

}  // namespace
}  // namespace rad
