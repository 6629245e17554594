// The 8-bit lightmap copy (RGBM PNG) against the floats it encodes, and the density checker.
#include "engine/output/lightmap_checker.h"
#include "engine/output/lightmap_png.h"

#include "tests/engine/lightmap_test_scene.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <random>

namespace rad {
namespace {

namespace fs = std::filesystem;

std::string fileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A PNG's IHDR, read from its bytes: width, height, bit depth, colour type (2 RGB, 6 RGBA).
struct PngHeader {
  uint32_t width = 0, height = 0;
  int bit_depth = 0, colour_type = -1;
};

PngHeader pngHeader(const std::string& bytes) {
  PngHeader h;
  if (bytes.size() < 26 || bytes.compare(0, 4, "\x89PNG") != 0 || bytes.compare(12, 4, "IHDR") != 0) return h;
  const auto be32 = [&](size_t at) {
    uint32_t v = 0;
    for (size_t i = 0; i < 4; ++i) v = v << 8 | static_cast<uint8_t>(bytes[at + i]);
    return v;
  };
  return {be32(16), be32(20), static_cast<uint8_t>(bytes[24]), static_cast<uint8_t>(bytes[25])};
}

// Texels spanning what a bake produces: black, moonlight, office light, direct sun, and
// strongly coloured ones (one channel far below the others).
LightmapImage wideRangeImage() {
  LightmapImage image(16, 16);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> decade(-3.0, 5.0);
  std::uniform_real_distribution<double> tint(0.0, 1.0);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const double e = std::pow(10.0, decade(rng));
      image.set(x, y, Rgb(e, e * tint(rng), e * tint(rng) * tint(rng)));
    }
  image.set(0, 0, Rgb(0.0));
  image.set(1, 0, Rgb(123456.5, 0.25, 1e-3));
  return image;
}

float maxChannel(const LightmapImage& image, int x, int y) {
  const Rgb c = image.at(x, y);
  return static_cast<float>(std::max({c.r, c.g, c.b}));
}

// Every decoded channel within the stated bound of the float (plus float rounding).
double expectWithinBound(const LightmapImage& exact, const LightmapImage& decoded, double range) {
  EXPECT_EQ(decoded.width, exact.width);
  EXPECT_EQ(decoded.height, exact.height);
  double worst_share = 0.0;  // error / bound: at most 1
  for (int y = 0; y < exact.height; ++y)
    for (int x = 0; x < exact.width; ++x) {
      const double bound = rgbmErrorBound(maxChannel(exact, x, y), range);
      const Rgb a = exact.at(x, y), b = decoded.at(x, y);
      for (int k = 0; k < 3; ++k) {
        const double err = std::abs(a[k] - b[k]);
        EXPECT_LE(err, bound * (1.0 + 1e-6)) << "texel " << x << "," << y << " channel " << k << ": " << a[k]
                                              << " decoded " << b[k];
        worst_share = std::max(worst_share, err / bound);
      }
    }
  return worst_share;
}

TEST(LightmapRgbm, RangeIsTheLargestChannelRoundedUp) {
  LightmapImage image(2, 1);
  image.set(0, 0, Rgb(3.2, 0.0, 1.0));
  image.set(1, 0, Rgb(0.5, 812.01, 2.0));
  EXPECT_EQ(rgbmRange(image), 813.0);
  EXPECT_EQ(rgbmRange(LightmapImage(4, 4)), 1.0);  // black: still a usable range
}

TEST(LightmapRgbm, DecodesWithinTheStatedErrorAndBlackStaysBlack) {
  const LightmapImage image = wideRangeImage();
  const double range = rgbmRange(image);
  const std::vector<uint8_t> rgba = encodeRgbm(image, range);
  EXPECT_EQ(rgba[0], 0);
  EXPECT_EQ(rgba[3], 0);  // black: M = 0
  const LightmapImage decoded = decodeRgbm(rgba, image.width, image.height, range);
  EXPECT_EQ(decoded.at(0, 0), Rgb(0.0));
  const double share = expectWithinBound(image, decoded, range);
  EXPECT_GT(share, 0.3);  // the bound is near what happens, not loose
  // The sun texel: the page's brightest, to within 0.2 %.
  EXPECT_NEAR(decoded.at(1, 0).r, 123456.5, 123456.5 * 0.002);
}

TEST(LightmapRgbm, PngIsEightBitRgbaWithoutAColourProfile) {
  const LightmapImage image = wideRangeImage();
  const fs::path path = test::freshTempDir("rgbm-png") / "page.rgbm.png";
  const double range = writeRgbmPng(path, image);
  EXPECT_EQ(range, rgbmRange(image));
  const std::string bytes = fileBytes(path);
  const PngHeader header = pngHeader(bytes);
  EXPECT_EQ(header.width, 16u);
  EXPECT_EQ(header.height, 16u);
  EXPECT_EQ(header.bit_depth, 8);
  EXPECT_EQ(header.colour_type, 6);  // RGBA
  // No gAMA, sRGB or iCCP chunk: a loader has no reason to apply a transfer curve.
  for (const char* chunk : {"gAMA", "sRGB", "iCCP"}) EXPECT_EQ(bytes.find(chunk), std::string::npos) << chunk;
  expectWithinBound(image, readRgbmPng(path, range), range);
}

TEST(LightmapRgbm, ReadingAMissingPngNamesTheFile) {
  try {
    readRgbmPng("/nonexistent/page_000.rgbm.png", 1.0);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/page_000.rgbm.png"), std::string::npos) << e.what();
  }
}

// Every page the bake writes has its PNG beside its EXR, and the two agree within the bound.
TEST(LightmapRgbm, WrittenPagesMatchTheirExr) {
  test::LitScene lit;
  lit.scene.materials = {Material{"m", Rgb(0.5), Rgb(0.0), false}};
  lit.addSurface(lit.addQuad(Vec3(0), Vec3(1, 0, 0), Vec3(0, 1, 0), 0, 0), false,
                 {Rgb(0.02, 0.01, 0.0), Rgb(350.0, 300.0, 250.0), Rgb(7.0), Rgb(95000.0, 1.0, 0.5)});
  BakeOptions options;
  options.texel_size = 0.125;
  options.lightmap_page_size = 32;
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, options);
  const fs::path dir = test::freshTempDir("rgbm-pages");
  const auto pages = writeLightmapPages(lit.polygons, lit.solution, atlas, dir);
  ASSERT_EQ(pages.size(), 1u);
  EXPECT_EQ(pages[0].encoded, "lightmaps/page_000.rgbm.png");
  EXPECT_EQ(pages[0].width, 32);
  EXPECT_EQ(pages[0].height, 32);
  const LightmapImage exr = readExr(dir / pages[0].hdr);
  EXPECT_EQ(pages[0].range, std::ceil(*std::max_element(exr.rgb.begin(), exr.rgb.end())));
  expectWithinBound(exr, readRgbmPng(dir / pages[0].encoded, pages[0].range), pages[0].range);
}

TEST(LightmapChecker, ChartTexelsAlternateAndTheRestIsBlack) {
  const test::LitScene lit = test::twoQuads();
  BakeOptions options;
  options.texel_size = 0.25;
  options.lightmap_page_size = 64;
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, options);
  const std::vector<uint8_t> rgb = checkerPage(atlas, 0);
  const int size = atlas.pageSize();
  ASSERT_EQ(rgb.size(), size_t(size) * size * 3);
  const auto sum = [&](int x, int y) {
    const size_t at = (size_t(y) * size + x) * 3;
    return rgb[at] + rgb[at + 1] + rgb[at + 2];
  };
  std::vector<bool> in_chart(size_t(size) * size, false);
  for (const Chart& c : atlas.charts()) {
    for (int j = 0; j < c.height; ++j)
      for (int i = 0; i < c.width; ++i) {
        in_chart[size_t(c.y + j) * size + c.x + i] = true;
        if (i + 1 < c.width) {
          EXPECT_NE(sum(c.x + i, c.y + j) > sum(c.x + i + 1, c.y + j), (i + j) % 2 == 1);
        }
        if (j + 1 < c.height) {
          EXPECT_NE(sum(c.x + i, c.y + j) > sum(c.x + i, c.y + j + 1), (i + j) % 2 == 1);
        }
        EXPECT_GT(sum(c.x + i, c.y + j), 0);
      }
  }
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      if (!in_chart[size_t(y) * size + x]) {
        EXPECT_EQ(sum(x, y), 0) << x << "," << y;
      }

  const fs::path dir = test::freshTempDir("checker");
  std::vector<LightmapPageFiles> pages(atlas.pageCount());
  writeCheckerPages(atlas, dir, pages);
  EXPECT_EQ(pages[0].checker, "lightmaps/checker_000.png");
  const PngHeader header = pngHeader(fileBytes(dir / pages[0].checker));
  EXPECT_EQ(header.width, uint32_t(size));
  EXPECT_EQ(header.colour_type, 2);  // RGB
}

}  // namespace
}  // namespace rad
