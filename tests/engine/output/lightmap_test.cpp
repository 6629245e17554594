#include "engine/output/atlas.h"
#include "engine/output/exr_pages.h"

#include "tests/engine/lightmap_test_scene.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace rad {
namespace {

BakeOptions smallPages(double texel) {
  BakeOptions options;
  options.texel_size = texel;
  options.lightmap_page_size = 32;
  return options;
}

// One 1 m square with the given quadrant irradiance, charted at `texel`.
test::LitScene square(const std::vector<Rgb>& quadrants) {
  test::LitScene lit;
  lit.scene.materials = {Material{"m", Rgb(0.5), Rgb(0.0), false}};
  lit.addSurface(lit.addQuad(Vec3(0), Vec3(1, 0, 0), Vec3(0, 1, 0), 0, 0), false, quadrants);
  return lit;
}

TEST(Lightmap, TexelIsTheMeanOfItsFourSubSamples) {
  const test::LitScene lit = square({Rgb(1), Rgb(2), Rgb(3), Rgb(4)});
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, smallPages(1.0 / 3.0));
  const Chart& c = atlas.chart(0);
  ASSERT_EQ(c.width, 3);
  const LightmapImage page = renderLightmapPages(lit.polygons, lit.solution, atlas).at(0);
  EXPECT_FLOAT_EQ(page.at(c.x, c.y).r, 1.0f);          // s, t low: quadrant 0
  EXPECT_FLOAT_EQ(page.at(c.x + 2, c.y).r, 2.0f);      // s high
  EXPECT_FLOAT_EQ(page.at(c.x, c.y + 2).r, 3.0f);      // t high: v grows down the image
  EXPECT_FLOAT_EQ(page.at(c.x + 2, c.y + 2).r, 4.0f);
  EXPECT_FLOAT_EQ(page.at(c.x + 1, c.y + 1).r, 2.5f);  // straddles all four quadrants
  EXPECT_FLOAT_EQ(page.at(c.x + 1, c.y).r, 1.5f);      // straddles quadrants 0 and 1
}

TEST(Lightmap, PaddingRingCopiesTheNearestChartTexel) {
  const test::LitScene lit = square({Rgb(1), Rgb(2), Rgb(3), Rgb(4)});
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, smallPages(0.25));
  const Chart& c = atlas.chart(0);
  const LightmapImage page = renderLightmapPages(lit.polygons, lit.solution, atlas).at(0);
  const int right = c.x + c.width - 1, bottom = c.y + c.height - 1;
  for (int d = 1; d <= Atlas::kPadding; ++d) {
    EXPECT_EQ(page.at(c.x - d, c.y + 1), page.at(c.x, c.y + 1));
    EXPECT_EQ(page.at(right + d, c.y + 1), page.at(right, c.y + 1));
    EXPECT_EQ(page.at(c.x + 1, c.y - d), page.at(c.x + 1, c.y));
    EXPECT_EQ(page.at(c.x + 1, bottom + d), page.at(c.x + 1, bottom));
    EXPECT_EQ(page.at(c.x - d, c.y - d), page.at(c.x, c.y));
    EXPECT_EQ(page.at(right + d, bottom + d), page.at(right, bottom));
  }
}

TEST(Lightmap, FrameTexelsOutsideThePolygonTakeInsideValues) {
  // A right triangle filling half of its frame; the solution's quadrant that lies wholly
  // outside it is dark. No texel of the chart may show that darkness (it would bleed into
  // the polygon's edge under bilinear filtering).
  test::LitScene lit = square({Rgb(5), Rgb(5), Rgb(5), Rgb(0)});
  lit.polygons[0].local_tris = {{Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)}};
  lit.polygons[0].triangles = {0};
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, smallPages(0.125));
  const Chart& c = atlas.chart(0);
  const LightmapImage page = renderLightmapPages(lit.polygons, lit.solution, atlas).at(0);
  for (int y = c.y - Atlas::kPadding; y < c.y + c.height + Atlas::kPadding; ++y)
    for (int x = c.x - Atlas::kPadding; x < c.x + c.width + Atlas::kPadding; ++x)
      ASSERT_FLOAT_EQ(page.at(x, y).g, 5.0f) << "texel " << x - c.x << ", " << y - c.y;
}

TEST(Lightmap, NeighbouringChartsKeepTheirOwnPadding) {
  const test::LitScene lit = test::twoQuads();
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, smallPages(0.25));
  const auto pages = renderLightmapPages(lit.polygons, lit.solution, atlas);
  for (const Chart& c : atlas.charts()) {
    const Rgb inside = pages[c.page].at(c.x, c.y);
    EXPECT_EQ(pages[c.page].at(c.x - Atlas::kPadding, c.y - Atlas::kPadding), inside)
        << "surface " << c.surface;
  }
}

TEST(Lightmap, NonFiniteIrradianceIsNeverWritten) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const test::LitScene lit = square({Rgb(nan), Rgb(inf), Rgb(-3), Rgb(1e300)});
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, smallPages(0.25));
  for (const LightmapImage& page : renderLightmapPages(lit.polygons, lit.solution, atlas))
    for (float v : page.rgb) {
      ASSERT_TRUE(std::isfinite(v));
      ASSERT_GE(v, 0.0f);
    }
}

TEST(Lightmap, ExrPagesRoundTripAsFullFloat) {
  // 1e5 lux (direct sun) overflows half floats (max 65504): the pages must be FLOAT.
  const test::LitScene lit = square({Rgb(123456.5, 0.25, 1e-3), Rgb(7), Rgb(8), Rgb(9)});
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, smallPages(0.25));
  const auto dir = test::freshTempDir("lightmap-exr");
  const auto pages = writeLightmapPages(lit.polygons, lit.solution, atlas, dir);
  ASSERT_EQ(pages.size(), 1u);
  const std::vector<std::string> uris{pages[0].hdr};
  ASSERT_EQ(uris, std::vector<std::string>{"lightmaps/page_000.exr"});
  const LightmapImage expected = renderLightmapPages(lit.polygons, lit.solution, atlas).at(0);
  const LightmapImage back = readExr(dir / uris[0]);
  ASSERT_EQ(back.width, 32);
  ASSERT_EQ(back.height, 32);
  EXPECT_EQ(back.rgb, expected.rgb);
  const Chart& c = atlas.chart(0);
  EXPECT_FLOAT_EQ(back.at(c.x, c.y).r, 123456.5f);
  const std::map<std::string, std::string> float_rgb{
      {"R", "float"}, {"G", "float"}, {"B", "float"}};
  EXPECT_EQ(exrChannelTypes(dir / uris[0]), float_rgb);
}

TEST(Lightmap, ReadingAMissingPageNamesTheFile) {
  try {
    readExr("/nonexistent/page_000.exr");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/page_000.exr"), std::string::npos);
  }
}

}  // namespace
}  // namespace rad
