// engine/lighting/grid_spacing: EN 12464-1's grid spacing and cell counts.
#include "engine/lighting/grid_spacing.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rad {
namespace {

// 5^log10(d) = d^log10(5): the rule written the other way round, as EN 12464-1's table reads.
double tableSpacing(double d) { return 0.2 * std::pow(d, std::log10(5.0)); }

TEST(GridSpacing, IsTwoTenthsTimesFiveToTheLogOfTheLongerSide) {
  EXPECT_NEAR(en12464Spacing(1.0), 0.2, 1e-12);
  EXPECT_NEAR(en12464Spacing(10.0), 1.0, 1e-12);
  EXPECT_NEAR(en12464Spacing(100.0), 5.0, 1e-12);
  EXPECT_NEAR(en12464Spacing(5.0), 0.616, 5e-4);  // the standard's table: 0.6 m for a 5 m room
  EXPECT_NEAR(en12464Spacing(50.0), 3.08, 5e-3);
  EXPECT_NEAR(en12464Spacing(5.0), tableSpacing(5.0), 1e-12);
  EXPECT_NEAR(en12464Spacing(50.0), tableSpacing(50.0), 1e-12);
  EXPECT_DOUBLE_EQ(en12464Spacing(1000.0), 10.0);  // 25 m by the formula, capped
}

TEST(GridSpacing, CellsAreNoLargerThanTheSpacingAndOfAspectHalfToTwo) {
  for (const double lu : {0.3, 1.0, 2.5, 5.0, 7.3, 20.0, 61.0})
    for (const double lv : {0.2, 0.9, 3.0, 5.0, 12.0, 48.0}) {
      const GridCells c = gridCells(lu, lv);
      const double p = en12464Spacing(std::max(lu, lv));
      EXPECT_LE(c.pu, p + 1e-12) << lu << " x " << lv;
      EXPECT_LE(c.pv, p + 1e-12) << lu << " x " << lv;
      EXPECT_GE(c.pu / c.pv, 0.5 - 1e-12) << lu << " x " << lv;
      EXPECT_LE(c.pu / c.pv, 2.0 + 1e-12) << lu << " x " << lv;
      EXPECT_NEAR(c.nu * c.pu, lu, 1e-9);
      EXPECT_NEAR(c.nv * c.pv, lv, 1e-9);
    }
}

TEST(GridSpacing, AFiveMetreSquareHasNineByNinePoints) {
  const GridCells c = gridCells(5.0, 5.0);  // p = 0.616: ceil(5 / 0.616) = 9
  EXPECT_EQ(c.nu, 9);
  EXPECT_EQ(c.nv, 9);
  EXPECT_NEAR(c.pu, 5.0 / 9.0, 1e-12);
}

TEST(GridSpacing, AGivenSpacingIsKept) {
  const GridCells c = gridCells(2.0, 1.0, 0.25, 0.25);
  EXPECT_EQ(c.nu, 8);
  EXPECT_EQ(c.nv, 4);
}

}  // namespace
}  // namespace rad
