// engine/lighting/grid_stats: Ē, Emin, Emax and the uniformities over the points computed.
#include "engine/lighting/grid_stats.h"

#include <gtest/gtest.h>

#include <vector>

namespace rad {
namespace {

TEST(GridStats, OverThePointsInside) {
  const std::vector<double> lux = {100.0, 200.0, 300.0, 4000.0};
  const std::vector<char> inside = {1, 1, 1, 0};
  const GridStats s = gridStats(lux, inside);
  EXPECT_EQ(s.points, 3u);
  EXPECT_DOUBLE_EQ(s.mean, 200.0);
  EXPECT_DOUBLE_EQ(s.min, 100.0);
  EXPECT_DOUBLE_EQ(s.max, 300.0);
  EXPECT_DOUBLE_EQ(s.u0, 0.5);
  EXPECT_DOUBLE_EQ(s.min_over_max, 1.0 / 3.0);
}

TEST(GridStats, UniformLightHasUniformityOne) {
  const std::vector<double> lux(25, 500.0);
  const std::vector<char> inside(25, 1);
  const GridStats s = gridStats(lux, inside);
  EXPECT_DOUBLE_EQ(s.u0, 1.0);
  EXPECT_DOUBLE_EQ(s.min_over_max, 1.0);
}

TEST(GridStats, DarkOrEmptyGridsAreZeroNotNan) {
  const std::vector<double> dark(4, 0.0);
  const std::vector<char> all(4, 1), none(4, 0);
  const GridStats d = gridStats(dark, all);
  EXPECT_EQ(d.u0, 0.0);
  EXPECT_EQ(d.min_over_max, 0.0);
  const GridStats e = gridStats(dark, none);
  EXPECT_EQ(e.points, 0u);
  EXPECT_EQ(e.mean, 0.0);
  EXPECT_EQ(e.min, 0.0);
}

}  // namespace
}  // namespace rad
