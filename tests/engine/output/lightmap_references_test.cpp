// A whole bake's lightmap references: scene.glb's RADIOSITY_lightmap extension against the files
// it names (EXR pages, their RGBM PNGs, the density checker, the directional pages), report.json's density table against
// the regions' requests, and the Khronos validator's verdict on the glb.
#include "engine/bake.h"
#include "engine/output/gltf_lightmap_extension.h"
#include "engine/output/lightmap_png.h"
#include "tests/engine/gltf_builder.h"
#include "tests/engine/gltf_validator.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <stb/stb_image.h>

#include <cstring>
#include <fstream>
#include <iostream>

namespace rad {
namespace {

namespace fs = std::filesystem;
using test::GltfBuilder;
using nlohmann::json;

// The JSON chunk of a glb, read by hand (the writer's own reader would hide its mistakes).
json glbJson(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_GE(bytes.size(), 20u);
  uint32_t length = 0, type = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  std::memcpy(&type, bytes.data() + 16, 4);
  EXPECT_EQ(type, 0x4E4F534Au);
  return json::parse(bytes.substr(20, length));
}

json quad(GltfBuilder& b, const std::array<Vec3, 4>& c) {
  std::vector<float> p;
  for (const Vec3& v : c) p.insert(p.end(), {float(v.x), float(v.y), float(v.z)});
  return {{"attributes", {{"POSITION", b.floats(p, "VEC3")}}}, {"indices", b.indices({0, 1, 2, 0, 2, 3})}};
}

// Three floors facing up under a lamp: "Floor" asks for 40 texels per metre, "Strip" (10 m long)
// for 100, which a 256-texel page cannot hold, and the third takes the bake's density.
fs::path threeFloorScene() {
  GltfBuilder b;
  b.node({{"name", "Floor"}, {"mesh", b.mesh({quad(b, {Vec3(0, 0, -1), Vec3(0, 0, 1), Vec3(2, 0, 1), Vec3(2, 0, -1)})})},
          {"extras", {{"radiosity", {{"texel_density", 40}}}}}});
  b.node({{"name", "Strip"}, {"mesh", b.mesh({quad(b, {Vec3(-4, 0, 1.5), Vec3(-4, 0, 1.6), Vec3(6, 0, 1.6), Vec3(6, 0, 1.5)})})},
          {"extras", {{"radiosity", {{"texel_density", 100}}}}}});
  b.node({{"name", "Side"}, {"mesh", b.mesh({quad(b, {Vec3(3, 0, -1), Vec3(3, 0, 1), Vec3(4, 0, 1), Vec3(4, 0, -1)})})}});
  b.node({{"name", "Lamp"}, {"translation", {1.0, 2.0, 0.0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  b.doc()["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc()["extensions"] = {{"KHR_lights_punctual", {{"lights", {{{"name", "lamp"}, {"type", "point"}, {"intensity", 500.0}}}}}}};
  return b.write("lightmap_references");
}

struct Baked {
  fs::path dir;
  json report, glb;
  BakeSummary summary;
};

const Baked& bakedOnce() {
  static const Baked baked = [] {
    Baked b;
    b.dir = test::freshTempDir("lightmap_references_bake");
    BakeOptions options;
    options.passes = 1;
    options.link_rays = 256;
    options.threads = 2;
    options.checkpoint_interval_s = 0.0;
    options.texel_density = 20.0;
    options.lightmap_page_size = 256;
    options.lightmap_checker = true;
    options.directional_lightmaps = true;
    b.summary = bake(threeFloorScene(), b.dir, options);
    std::ifstream in(b.dir / "report.json");
    b.report = json::parse(in);
    b.glb = glbJson(b.dir / "scene.glb");
    return b;
  }();
  return baked;
}

const json& rowOf(const json& table, const std::string& node) {
  for (const json& row : table["regions"])
    if (row.value("node", "") == node) return row;
  static const json none;
  ADD_FAILURE() << "no row for '" << node << "' in " << table.dump();
  return none;
}

TEST(LightmapReferences, EveryLightmappedPrimitiveNamesItsPageInTheExtension) {
  const json& g = bakedOnce().glb;
  ASSERT_TRUE(g.contains("extensionsUsed"));
  EXPECT_NE(std::find(g["extensionsUsed"].begin(), g["extensionsUsed"].end(), kLightmapExtension), g["extensionsUsed"].end());
  const json required = g.value("extensionsRequired", json::array());
  EXPECT_EQ(std::find(required.begin(), required.end(), kLightmapExtension), required.end());
  const json& root = g["extensions"][kLightmapExtension];
  EXPECT_EQ(root["quantity"], "irradiance_lux");
  EXPECT_EQ(root["texCoord"], 1);
  size_t lightmapped = 0;
  for (const json& mesh : g["meshes"])
    for (const json& prim : mesh["primitives"]) {
      if (!prim["attributes"].contains("TEXCOORD_1")) continue;
      ++lightmapped;
      const json& ext = prim["extensions"][kLightmapExtension];
      ASSERT_TRUE(ext.is_object()) << prim.dump();
      EXPECT_EQ(ext["texCoord"], 1);
      const int page = ext["page"];
      EXPECT_EQ(page, prim["extras"]["lightmap"]["page"]) << "the extras, kept for compatibility, agree";
      ASSERT_LT(page, int(root["pages"].size()));
    }
  EXPECT_EQ(lightmapped, 3u);
}

TEST(LightmapReferences, PagesResolveToFilesAndThePngMatchesTheExr) {
  const Baked& b = bakedOnce();
  const json& root = b.glb["extensions"][kLightmapExtension];
  ASSERT_GE(root["pages"].size(), 1u);
  double worst = 0.0;  // error / stated bound, over every texel of every page
  for (const json& page : root["pages"]) {
    const LightmapImage exr = readExr(b.dir / page["hdr"].get<std::string>());
    EXPECT_EQ(page["width"], exr.width);
    EXPECT_EQ(page["height"], exr.height);
    const json& encoded = page["encoded"];
    EXPECT_EQ(encoded["encoding"], "RGBM");
    const json& texture = b.glb["textures"].at(encoded["texture"].get<size_t>());
    const json& image = b.glb["images"].at(texture["source"].get<size_t>());
    EXPECT_EQ(image["mimeType"], "image/png");
    const json& sampler = b.glb["samplers"].at(texture["sampler"].get<size_t>());
    EXPECT_EQ(sampler["magFilter"], 9729);  // LINEAR
    EXPECT_EQ(sampler["minFilter"], 9729);
    EXPECT_EQ(sampler["wrapS"], 33071);  // CLAMP_TO_EDGE
    EXPECT_EQ(sampler["wrapT"], 33071);
    const double range = encoded["range"];
    EXPECT_EQ(range, rgbmRange(exr));
    const LightmapImage png = readRgbmPng(b.dir / image["uri"].get<std::string>(), range);
    ASSERT_EQ(png.rgb.size(), exr.rgb.size());
    for (size_t t = 0; t * 3 < exr.rgb.size(); ++t) {
      const double largest = std::max({exr.rgb[t * 3], exr.rgb[t * 3 + 1], exr.rgb[t * 3 + 2]});
      const double bound = rgbmErrorBound(largest, range);
      for (int k = 0; k < 3; ++k) {
        const double err = std::abs(double(png.rgb[t * 3 + k]) - exr.rgb[t * 3 + k]);
        ASSERT_LE(err, bound * (1.0 + 1e-6)) << "texel " << t << " channel " << k;
        if (largest > range / 255.0) worst = std::max(worst, err / largest);
      }
    }
    ASSERT_TRUE(page.contains("checker"));
    EXPECT_TRUE(fs::exists(b.dir / page["checker"].get<std::string>()));
    // The directional page: its EXR on the same atlas, and its PNG the EXR's bytes.
    ASSERT_TRUE(page.contains("direction")) << page.dump();
    const json& direction = page["direction"];
    const LightmapImage dir_exr = readExr(b.dir / direction["hdr"].get<std::string>());
    EXPECT_EQ(dir_exr.width, exr.width);
    const json& dir_texture = b.glb["textures"].at(direction["texture"].get<size_t>());
    const json& dir_image = b.glb["images"].at(dir_texture["source"].get<size_t>());
    int w = 0, h = 0, channels = 0;
    const fs::path dir_png = b.dir / dir_image["uri"].get<std::string>();
    unsigned char* bytes = stbi_load(dir_png.c_str(), &w, &h, &channels, 3);
    ASSERT_NE(bytes, nullptr) << dir_png;
    ASSERT_EQ(size_t(w) * h * 3, dir_exr.rgb.size());
    double worst_byte = 0.0;
    for (size_t i = 0; i < dir_exr.rgb.size(); ++i)
      worst_byte = std::max(worst_byte, std::abs(bytes[i] / 255.0 - dir_exr.rgb[i]));
    stbi_image_free(bytes);
    EXPECT_LE(worst_byte, 0.5 / 255.0 + 1e-6);
    // Only the lamp lights these floors: every lit texel's D is a unit vector, up and away.
    size_t lit = 0;
    for (size_t t = 0; t * 3 < exr.rgb.size(); ++t) {
      if (exr.rgb[t * 3 + 1] <= 1.0) continue;
      const Vec3 d(2.0 * dir_exr.rgb[t * 3] - 1.0, 2.0 * dir_exr.rgb[t * 3 + 1] - 1.0, 2.0 * dir_exr.rgb[t * 3 + 2] - 1.0);
      ASSERT_NEAR(glm::length(d), 1.0, 0.01) << "texel " << t;
      ASSERT_GT(d.y, 0.0) << "texel " << t;
      ++lit;
    }
    EXPECT_GT(lit, 100u);
  }
  // Measured, for docs/outputs.md: the largest error relative to the texel's largest channel.
  std::cout << "RGBM: largest |png - exr| / texel max channel = " << worst << "\n";
  EXPECT_LE(worst, 0.5 / 255.0 * 2.0 + 1e-6);
}

TEST(LightmapReferences, DensityTableFollowsTheRegionsAndWarnsOfTheShrunkChart) {
  const Baked& b = bakedOnce();
  const json& table = b.report["lightmaps"]["texel_density"];
  EXPECT_EQ(table, b.glb["extensions"][kLightmapExtension]["texel_density"]) << "report.json and scene.glb agree";
  EXPECT_EQ(table["regions"].size(), 3u);  // one row per region, whatever the chart count
  const json& floor = rowOf(table, "Floor");
  EXPECT_EQ(floor["requested"], 40.0);
  // 2 m (and the frame's hair of margin) at 40 texels per metre: 80 texels rounded up to whole ones.
  EXPECT_GE(floor["min"].get<double>(), 40.0);
  EXPECT_LE(floor["min"].get<double>(), 40.5 + 1e-6);
  EXPECT_EQ(floor["shrunk_charts"], 0);
  const json& strip = rowOf(table, "Strip");
  EXPECT_EQ(strip["shrunk_charts"], 1);
  EXPECT_NEAR(strip["min"].get<double>(), 25.2, 1e-6);  // 252 usable texels over 10 m
  const json& side = rowOf(table, "");
  EXPECT_EQ(side["requested"], 20.0);
  EXPECT_GE(side["min"].get<double>(), 20.0);
  EXPECT_LE(side["min"].get<double>(), 20.5 + 1e-6);
  bool warned = false;
  for (const std::string& w : b.summary.warnings) warned |= w.find("region 'Strip': 1 of 1 lightmap charts") == 0;
  EXPECT_TRUE(warned) << json(b.summary.warnings).dump();
  EXPECT_EQ(b.report["warnings"], json(b.summary.warnings));
}

TEST(LightmapReferences, TheGlbPassesTheKhronosValidatorWithoutWarnings) {
  REQUIRE_VALIDATOR();
  const Baked& b = bakedOnce();
  const json report = test::validate(b.dir / "scene.glb");
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report["issues"]["numErrors"], 0) << report["issues"]["messages"].dump(2);
  EXPECT_EQ(report["issues"]["numWarnings"], 0) << report["issues"]["messages"].dump(2);
  // What the validator says about the vendor extension and the textures only it references:
  // information (severity 2) at most.
  for (const json& m : report["issues"]["messages"]) {
    std::cout << "validator: " << m["code"] << " severity " << m["severity"] << " " << m.value("pointer", "") << "\n";
    EXPECT_GE(m["severity"].get<int>(), 2) << m.dump();
  }
  // The external images were loaded and recognised as the PNGs they claim to be.
  size_t pngs = 0;
  for (const json& r : report["info"]["resources"])
    pngs += r.value("pointer", "").rfind("/images/", 0) == 0 && r.value("mimeType", "") == "image/png";
  EXPECT_EQ(pngs, 2 * b.glb["extensions"][kLightmapExtension]["pages"].size()) << "each page's RGBM and directions";
}

}  // namespace
}  // namespace rad
