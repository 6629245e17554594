#include "engine/output/atlas.h"

#include "tests/engine/lightmap_test_scene.h"

#include <gtest/gtest.h>

#include <random>

namespace rad {
namespace {

struct Cell {
  int page, x0, y0, x1, y1;  // chart plus padding, half-open
};

Cell cellOf(const Chart& c) {
  const int p = Atlas::kPadding;
  return {c.page, c.x - p, c.y - p, c.x + c.width + p, c.y + c.height + p};
}

bool overlap(const Cell& a, const Cell& b) {
  return a.page == b.page && a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
}

// Every chart with its padding inside its page, and no two overlapping; returns the cells.
std::vector<Cell> expectChartsOnTheirPagesApart(const Atlas& atlas) {
  std::vector<Cell> cells;
  for (const Chart& c : atlas.charts()) {
    const Cell cell = cellOf(c);
    EXPECT_GE(cell.x0, 0);
    EXPECT_GE(cell.y0, 0);
    EXPECT_LE(cell.x1, atlas.pageSize());
    EXPECT_LE(cell.y1, atlas.pageSize());
    EXPECT_LT(c.page, atlas.pageCount());
    cells.push_back(cell);
  }
  for (size_t a = 0; a < cells.size(); ++a)
    for (size_t b = a + 1; b < cells.size(); ++b)
      EXPECT_FALSE(overlap(cells[a], cells[b])) << "charts " << a << " and " << b;
  return cells;
}

// Many random rectangles, as single-surface polygons.
test::LitScene randomRectangles(int count, unsigned seed) {
  test::LitScene lit;
  lit.scene.materials = {Material{"m", Rgb(0.5), Rgb(0.0), false}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> size(0.01, 3.0);
  for (int i = 0; i < count; ++i) {
    const uint32_t p =
        lit.addQuad(Vec3(i, 0, 0), Vec3(size(rng), 0, 0), Vec3(0, size(rng), 0), 0, 0);
    lit.addSurface(p, false, {Rgb(1.0)});
  }
  return lit;
}

TEST(Atlas, ChartSizeIsFrameEdgeOverTexelRoundedUp) {
  const test::LitScene lit = test::twoQuads();
  BakeOptions options;
  options.texel_size = 0.3;
  options.lightmap_page_size = 64;
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, options);
  ASSERT_EQ(atlas.charts().size(), 3u);
  EXPECT_DOUBLE_EQ(atlas.texelSize(), 0.3);
  EXPECT_EQ(atlas.chart(0).width, 7);  // 2 m / 0.3 = 6.67
  EXPECT_EQ(atlas.chart(0).height, 4);  // 1 m / 0.3 = 3.33
  EXPECT_EQ(atlas.chart(1).width, 4);
  EXPECT_EQ(atlas.chart(2).height, 4);  // the back side has its own chart
  EXPECT_EQ(atlas.pageCount(), 1);
}

TEST(Atlas, UvMapsFrameToChartTexelEdges) {
  const test::LitScene lit = test::twoQuads();
  BakeOptions options;
  options.texel_size = 0.1;
  options.lightmap_page_size = 128;
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, options);
  const Chart& c = atlas.chart(0);
  const double size = atlas.pageSize();
  EXPECT_EQ(atlas.uv(0, 0.0, 0.0), Vec2(c.x, c.y) / size);
  EXPECT_EQ(atlas.uv(0, 1.0, 1.0), Vec2(c.x + c.width, c.y + c.height) / size);
  // Texel centres sample the frame at (i + 0.5) / w.
  const Vec2 centre = atlas.uv(0, 3.5 / c.width, 2.5 / c.height) * size;
  EXPECT_NEAR(centre.x, c.x + 3.5, 1e-9);
  EXPECT_NEAR(centre.y, c.y + 2.5, 1e-9);
}

TEST(Atlas, PackedChartsNeverOverlapAndStayOnTheirPage) {
  const test::LitScene lit = randomRectangles(300, 7);
  BakeOptions options;
  options.texel_size = 0.05;
  options.lightmap_page_size = 256;
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, options);
  EXPECT_GT(atlas.pageCount(), 1);
  const std::vector<Cell> cells = expectChartsOnTheirPagesApart(atlas);
  // Shelf packing fills every page but the last one well.
  size_t used = 0;
  for (const Cell& c : cells)
    if (c.page < atlas.pageCount() - 1) used += size_t(c.x1 - c.x0) * (c.y1 - c.y0);
  EXPECT_GT(double(used) / (double(atlas.pageCount() - 1) * 256 * 256), 0.7);
}

// The charts' texels are fixed by the texel size; the page is the smallest halving of the
// allowed one that holds them all on one page (a quarter of the image for the same lightmap).
TEST(Atlas, ChartsThatFitASmallerPageGetIt) {
  const test::LitScene lit = randomRectangles(300, 7);
  BakeOptions options;
  options.texel_size = 0.05;
  options.lightmap_page_size = 256;
  const Atlas packed = Atlas::build(lit.polygons, lit.solution, options);
  ASSERT_GT(packed.pageCount(), 1);  // more than one 256² page: nothing to shrink
  EXPECT_EQ(packed.pageSize(), 256);
  size_t padded = 0;
  for (const Chart& c : packed.charts()) padded += size_t(c.width + 2 * Atlas::kPadding) * (c.height + 2 * Atlas::kPadding);

  options.lightmap_page_size = 4096;
  const Atlas shrunk = Atlas::build(lit.polygons, lit.solution, options);
  EXPECT_EQ(shrunk.pageCount(), 1);
  EXPECT_LT(shrunk.pageSize(), 4096);
  EXPECT_GE(shrunk.pageSize(), 256);
  EXPECT_EQ(shrunk.texelSize(), packed.texelSize());
  EXPECT_EQ(shrunk.texelCount(), packed.texelCount());
  // It holds the padded charts, and half of it would not have.
  EXPECT_GE(double(shrunk.pageSize()) * shrunk.pageSize(), double(padded));
  expectChartsOnTheirPagesApart(shrunk);
  options.lightmap_page_size = shrunk.pageSize() / 2;
  EXPECT_GT(Atlas::build(lit.polygons, lit.solution, options).pageCount(), 1);
}

TEST(Atlas, IsDeterministic) {
  const test::LitScene lit = randomRectangles(100, 3);
  BakeOptions options;
  options.lightmap_page_size = 128;
  options.target_texels = 20000;
  const Atlas a = Atlas::build(lit.polygons, lit.solution, options);
  const Atlas b = Atlas::build(lit.polygons, lit.solution, options);
  ASSERT_EQ(a.charts().size(), b.charts().size());
  for (size_t i = 0; i < a.charts().size(); ++i) {
    EXPECT_EQ(a.charts()[i].page, b.charts()[i].page);
    EXPECT_EQ(a.charts()[i].x, b.charts()[i].x);
    EXPECT_EQ(a.charts()[i].y, b.charts()[i].y);
  }
}

TEST(Atlas, AutomaticTexelSizeGivesAboutTheTargetCount) {
  const test::LitScene lit = randomRectangles(50, 11);
  BakeOptions options;
  options.texel_size = 0.0;
  options.target_texels = 100000;
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, options);
  // Rounding each chart up adds at most one row and column per chart.
  EXPECT_GT(atlas.texelCount(), 90000u);
  EXPECT_LT(atlas.texelCount(), 130000u);
}

TEST(Atlas, TexelGrowsSoNoChartExceedsThePage) {
  test::LitScene lit;
  lit.scene.materials = {Material{"m", Rgb(0.5), Rgb(0.0), false}};
  lit.addSurface(lit.addQuad(Vec3(0), Vec3(100, 0, 0), Vec3(0, 1, 0), 0, 0), false, {Rgb(1)});
  BakeOptions options;
  options.texel_size = 0.01;  // would be 10000 texels wide
  options.lightmap_page_size = 64;
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, options);
  EXPECT_LE(atlas.chart(0).width + 2 * Atlas::kPadding, 64);
  EXPECT_GE(atlas.chart(0).width, 59);
  EXPECT_EQ(atlas.pageCount(), 1);
}

}  // namespace
}  // namespace rad
