// Texel density in texels per metre: the bake's (texel_density, the inverse of texel_size) and
// each region's (node extras.radiosity.texel_density), honoured by the atlas chart by chart,
// and the per-region table of what the charts got.
#include "engine/output/texel_density.h"

#include "engine/core/types.h"
#include "engine/scene/gltf_import.h"
#include "tests/engine/gltf_builder.h"
#include "tests/engine/lightmap_test_scene.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rad {
namespace {

using test::GltfBuilder;
using test::json;

// Three rectangles: a 2 × 1 m floor (region 0), a 1 × 1 m panel (region 1), a 10 × 0.1 m strip
// (region 2).
test::LitScene threeRegions() {
  test::LitScene lit;
  lit.scene.materials = {Material{"m", Rgb(0.5), Rgb(0.0), false}};
  const uint32_t floor = lit.addQuad(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 0, -1), 0, 0);
  const uint32_t panel = lit.addQuad(Vec3(0, 0, -3), Vec3(1, 0, 0), Vec3(0, 1, 0), 0, 1);
  const uint32_t strip = lit.addQuad(Vec3(0, 0, -6), Vec3(10, 0, 0), Vec3(0, 0.1, 0), 0, 2);
  lit.polygons[panel].region = 1;
  lit.polygons[strip].region = 2;
  for (const uint32_t p : {floor, panel, strip}) lit.addSurface(p, false, {Rgb(1.0)});
  lit.scene.regions.resize(3);
  lit.scene.regions[1].node = "Panel";
  lit.scene.regions[2].node = "Strip";
  return lit;
}

TEST(TexelDensity, DensityIsTheInverseOfTexelSize) {
  const test::LitScene lit = test::twoQuads();
  BakeOptions by_size, by_density;
  by_size.texel_size = 0.125;
  by_density.texel_density = 8.0;
  by_size.lightmap_page_size = by_density.lightmap_page_size = 64;
  const Atlas a = Atlas::build(lit.polygons, lit.solution, by_size);
  const Atlas b = Atlas::build(lit.polygons, lit.solution, by_density);
  EXPECT_DOUBLE_EQ(b.texelSize(), 0.125);
  for (size_t s = 0; s < a.charts().size(); ++s) {
    EXPECT_EQ(a.charts()[s].width, b.charts()[s].width);
    EXPECT_EQ(a.charts()[s].height, b.charts()[s].height);
  }
  EXPECT_EQ(b.chart(0).width, 16);  // 2 m × 8 texels per metre
}

TEST(TexelDensity, BothSetIsRefusedNamingBoth) {
  BakeOptions options;
  options.texel_size = 0.05;
  options.texel_density = 40;
  try {
    checkTexelDensityOptions(options);
    FAIL() << "expected a refusal";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("texel_size (0.05 m)"), std::string::npos) << what;
    EXPECT_NE(what.find("texel_density (40 texels per metre)"), std::string::npos) << what;
  }
  options.texel_size = 0.0;
  EXPECT_NO_THROW(checkTexelDensityOptions(options));
}

TEST(TexelDensity, RegionsSizeTheirOwnChartsAndALongOneShrinksAlone) {
  const test::LitScene lit = threeRegions();
  BakeOptions options;
  options.texel_density = 10.0;
  options.lightmap_page_size = 128;  // 124 usable texels
  const std::vector<double> density{0.0, 32.0, 100.0};
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, options, density);
  EXPECT_DOUBLE_EQ(atlas.texelSize(), 0.1);  // the bake's, not lowered by the strip
  EXPECT_EQ(atlas.chart(0).width, 20);       // 2 m × 10
  EXPECT_EQ(atlas.chart(1).width, 32);       // 1 m × 32
  EXPECT_EQ(atlas.chart(1).height, 32);
  EXPECT_EQ(atlas.chart(2).width, 124);      // 10 m × 100 would be 1000: shrunk to the page
  EXPECT_EQ(atlas.chart(2).height, 2);       // both ways alike: 0.1 m × 12.4 rounded up

  const auto rows = densityByRegion(atlas, lit.polygons, lit.solution, lit.scene.regions, options);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].node, "");
  EXPECT_DOUBLE_EQ(*rows[0].requested, 10.0);
  EXPECT_DOUBLE_EQ(rows[0].min_texels_per_m, 10.0);
  EXPECT_EQ(rows[0].shrunk_charts, 0u);
  EXPECT_EQ(rows[1].node, "Panel");
  EXPECT_DOUBLE_EQ(*rows[1].requested, 10.0);  // threeRegions() sets none on the region: the bake's
  // The table reads the regions' own densities: give them the ones the atlas was built with.
  test::LitScene with = lit;
  with.scene.regions[1].texel_density = 32.0;
  with.scene.regions[2].texel_density = 100.0;
  const auto own = densityByRegion(atlas, with.polygons, with.solution, with.scene.regions, options);
  EXPECT_DOUBLE_EQ(*own[1].requested, 32.0);
  EXPECT_DOUBLE_EQ(own[1].min_texels_per_m, 32.0);
  EXPECT_EQ(own[1].shrunk_charts, 0u);
  EXPECT_EQ(own[2].shrunk_charts, 1u);
  EXPECT_NEAR(own[2].min_texels_per_m, 12.4, 1e-9);
  EXPECT_NEAR(own[2].max_texels_per_m, 20.0, 1e-9);  // 2 texels over 0.1 m
  const auto warnings = densityWarnings(own, 128);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("region 'Strip': 1 of 1 lightmap charts got fewer than the 100 texels per metre"),
            std::string::npos) << warnings[0];

  const json table = densityJson(own);
  EXPECT_EQ(table["unit"], "texels_per_metre");
  EXPECT_EQ(table["regions"].size(), 3u);
  EXPECT_FALSE(table["regions"][0].contains("node"));
  EXPECT_EQ(table["regions"][2]["node"], "Strip");
  EXPECT_NEAR(table["min"].get<double>(), 10.0, 1e-9);
  EXPECT_NEAR(table["max"].get<double>(), 32.0, 1e-9);
}

// The texel budget (target_texels) goes to the surfaces without a density of their own.
TEST(TexelDensity, TheBudgetSkipsRegionsWithTheirOwnDensity) {
  const test::LitScene lit = threeRegions();
  BakeOptions options;
  options.target_texels = 2 * 400;  // the 2 m² floor alone: 20 texels per metre
  options.lightmap_page_size = 128;
  const std::vector<double> density{0.0, 32.0, 50.0};
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, options, density);
  EXPECT_NEAR(atlas.texelSize(), 0.05, 1e-12);
  EXPECT_EQ(atlas.chart(0).width, 40);
}

TEST(TexelDensity, RegionExtrasAreReadAndInherited) {
  GltfBuilder b;
  const std::vector<float> p = {0, 0, 0, 0, 0, 1, 1, 0, 1, 1, 0, 0};
  const json quad = {{"attributes", {{"POSITION", b.floats(p, "VEC3")}}}, {"indices", b.indices({0, 1, 2, 0, 2, 3})}};
  const int room = b.node({{"name", "Room"}, {"mesh", b.mesh({quad})},
                           {"extras", {{"radiosity", {{"texel_density", 40}}}}}});
  b.child(room, {{"name", "Desk"}, {"mesh", b.mesh({quad})}, {"extras", {{"radiosity", {{"tolerance", 0.01}}}}}});
  const Scene scene = loadGltf(b.write("texel_density_region"));
  ASSERT_EQ(scene.regions.size(), 3u);
  EXPECT_FALSE(scene.regions[0].texel_density.has_value());
  EXPECT_EQ(scene.regions[1].texel_density, 40.0);
  EXPECT_EQ(scene.regions[2].texel_density, 40.0);  // the child inherits it
  EXPECT_EQ(regionTexelDensities(scene.regions), (std::vector<double>{0.0, 40.0, 40.0}));
}

TEST(TexelDensity, BadRegionDensityIsRefusedByNodeAndKey) {
  for (const json& bad : {json(0), json(-3), json("40")}) {
    GltfBuilder b;
    const std::vector<float> p = {0, 0, 0, 0, 0, 1, 1, 0, 1, 1, 0, 0};
    const json quad = {{"attributes", {{"POSITION", b.floats(p, "VEC3")}}}, {"indices", b.indices({0, 1, 2, 0, 2, 3})}};
    b.node({{"name", "Wall"}, {"mesh", b.mesh({quad})}, {"extras", {{"radiosity", {{"texel_density", bad}}}}}});
    const auto path = b.write("texel_density_bad");
    try {
      loadGltf(path);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path.string() + ": nodes[0] 'Wall'.extras.radiosity.texel_density: "), std::string::npos)
          << what;
      EXPECT_EQ(what.find('\n'), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace rad
