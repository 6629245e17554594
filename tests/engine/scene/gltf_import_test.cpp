// engine/scene/gltf_import.cpp: loadGltf on small hand-built files and the shared scenes.
#include "engine/scene/gltf_import.h"
#include "tests/engine/gltf_builder.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace rad {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::base64;
using test::GltfBuilder;

// The unit right triangle in z = 0, counter-clockwise seen from +Z.
const std::vector<float> kTriangle = {0, 0, 0, 1, 0, 0, 0, 1, 0};

json trianglePrimitive(GltfBuilder& b) { return {{"attributes", {{"POSITION", b.floats(kTriangle, "VEC3")}}}}; }

void expectNear(const Vec3& actual, const Vec3& expected, double tol = 1e-6) {
  EXPECT_NEAR(actual.x, expected.x, tol);
  EXPECT_NEAR(actual.y, expected.y, tol);
  EXPECT_NEAR(actual.z, expected.z, tol);
}

// The InputError message of loading `path`; fails the test when it loads.
std::string refusal(const fs::path& path) {
  try {
    loadGltf(path);
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path.filename().string()), std::string::npos) << "names the file: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
    return message;
  }
  ADD_FAILURE() << "loaded " << path;
  return {};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(GltfImport, TranslationRotationScalePlaceVertices) {
  GltfBuilder b;
  const double h = std::sqrt(0.5);
  b.node({{"mesh", b.mesh({trianglePrimitive(b)})}, {"translation", {1, 2, 3}},
          {"rotation", {0, 0, h, h}},  // 90° about +Z
          {"scale", {2, 2, 2}}});
  const Scene scene = loadGltf(b.write("trs"));
  ASSERT_EQ(scene.triangles.size(), 1u);
  const Triangle& t = scene.triangles[0];
  // T·R·S: scale by 2, turn x into y, then shift by (1, 2, 3).
  expectNear(t.p[0], {1, 2, 3});
  expectNear(t.p[1], {1, 4, 3});
  expectNear(t.p[2], {-1, 2, 3});
  expectNear(t.p_local[1], {1, 0, 0});
  expectNear(t.normal(), {0, 0, 1});
  ASSERT_EQ(scene.primitives.size(), 1u);
  EXPECT_NEAR(scene.primitives[0].world[3][0], 1.0, 1e-12);
}

TEST(GltfImport, MatrixAndNestedNodesCompose) {
  GltfBuilder b;
  const int mesh = b.mesh({trianglePrimitive(b)});
  b.doc()["nodes"].push_back({{"mesh", mesh}, {"translation", {0, 0, 5}}});
  // Column-major: a translation by (10, 0, 0) in the last column.
  b.node({{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 10, 0, 0, 1}}, {"children", {0}}});
  const Scene scene = loadGltf(b.write("matrix"));
  ASSERT_EQ(scene.triangles.size(), 1u);
  expectNear(scene.triangles[0].p[1], {11, 0, 5});
}

TEST(GltfImport, NegativeScaleKeepsTheGeometricFront) {
  GltfBuilder b;
  const int normals = b.floats({0, 0, 1, 0, 0, 1, 0, 0, 1}, "VEC3");
  b.node({{"mesh", b.mesh({{{"attributes", {{"POSITION", b.floats(kTriangle, "VEC3")}, {"NORMAL", normals}}}}})},
          {"scale", {-1, 1, 1}}});
  const Scene scene = loadGltf(b.write("mirror"));
  ASSERT_EQ(scene.triangles.size(), 1u);
  const Triangle& t = scene.triangles[0];
  // The mirror image of a +Z-facing triangle under x → −x still faces +Z (the normal
  // transforms by the inverse transpose); kept vertex order would face −Z.
  expectNear(t.normal(), {0, 0, 1});
  // p and p_local stay in the same vertex order.
  for (int k = 0; k < 3; ++k) expectNear(t.p[k], {-t.p_local[k].x, t.p_local[k].y, t.p_local[k].z});
  EXPECT_TRUE(scene.primitives[0].has_normals);
}

TEST(GltfImport, StripsAndFansBecomeTriangles) {
  GltfBuilder b;
  // Strip zig-zag: 5 vertices → 3 triangles covering area 1.5.
  const int strip = b.floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0}, "VEC3");
  // Fan around the origin over a half disc: 6 vertices → 4 triangles.
  std::vector<float> fan = {0, 0, 0};
  for (int i = 0; i <= 4; ++i) {
    fan.push_back(static_cast<float>(std::cos(i * M_PI / 4)));
    fan.push_back(static_cast<float>(std::sin(i * M_PI / 4)));
    fan.push_back(0.f);
  }
  const int fanAccessor = b.floats(fan, "VEC3");
  b.node({{"mesh", b.mesh({{{"attributes", {{"POSITION", strip}}}, {"mode", 5}},
                           {{"attributes", {{"POSITION", fanAccessor}}}, {"mode", 6}}})}});
  const Scene scene = loadGltf(b.write("strip_fan"));
  ASSERT_EQ(scene.triangles.size(), 7u);
  ASSERT_EQ(scene.primitives.size(), 2u);
  EXPECT_EQ(scene.primitives[0].triangle_count, 3u);
  EXPECT_EQ(scene.primitives[1].triangle_count, 4u);
  double stripArea = 0, fanArea = 0;
  for (const Triangle& t : scene.triangles) {
    expectNear(t.normal(), {0, 0, 1});  // every triangle keeps the strip's front
    (t.source == 0 ? stripArea : fanArea) += t.area();
  }
  EXPECT_NEAR(stripArea, 1.5, 1e-6);
  EXPECT_NEAR(fanArea, 4 * 0.5 * std::sin(M_PI / 4), 1e-6);
}

TEST(GltfImport, PointsAreSkippedWithAWarning) {
  GltfBuilder b;
  const int points = b.floats({5, 5, 5, 6, 6, 6}, "VEC3");
  b.node({{"mesh", b.mesh({{{"attributes", {{"POSITION", points}}}, {"mode", 0}}, trianglePrimitive(b)})}});
  const Scene scene = loadGltf(b.write("points"));
  EXPECT_EQ(scene.triangles.size(), 1u);
  ASSERT_FALSE(scene.warnings.empty());
  EXPECT_TRUE(contains(scene.warnings[0], "meshes[0].primitives[0]")) << scene.warnings[0];
}

TEST(GltfImport, IndexedAndNonIndexedAgree) {
  GltfBuilder b;
  const int quad = b.floats({0, 0, 0, 2, 0, 0, 2, 1, 0, 0, 1, 0}, "VEC3");
  const int idx = b.indices({0, 1, 2, 0, 2, 3});
  const int flat = b.floats({0, 0, 0, 2, 0, 0, 2, 1, 0, 0, 0, 0, 2, 1, 0, 0, 1, 0}, "VEC3");
  b.node({{"mesh", b.mesh({{{"attributes", {{"POSITION", quad}}}, {"indices", idx}},
                           {{"attributes", {{"POSITION", flat}}}}})}});
  const Scene scene = loadGltf(b.write("indexed"));
  ASSERT_EQ(scene.triangles.size(), 4u);
  for (int t = 0; t < 2; ++t)
    for (int k = 0; k < 3; ++k) expectNear(scene.triangles[t].p[k], scene.triangles[t + 2].p[k], 0.0);
}

TEST(GltfImport, DegenerateTrianglesAreCountedThenDropped) {
  GltfBuilder b;
  const int pos = b.floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 1, 2, 2, 2}, "VEC3");
  b.node({{"mesh", b.mesh({{{"attributes", {{"POSITION", pos}}}}})}});
  const Scene scene = loadGltf(b.write("degenerate"));
  EXPECT_EQ(scene.input_triangles, 2u);
  EXPECT_EQ(scene.triangles.size(), 1u);
}

TEST(GltfImport, TexcoordsNormalizedBytesFollowTheSpec) {
  GltfBuilder b;
  const int pos = b.floats(kTriangle, "VEC3");
  // Three VEC2 of normalized unsigned bytes, one per 4-byte word (byteStride 4), written
  // as little-endian words: (0, 255), (128, 0), (255, 255).
  const int words = b.indices({0x0000FF00u, 0x00000080u, 0x0000FFFFu});
  const int view = b.doc()["accessors"][words]["bufferView"].get<int>();
  b.doc()["bufferViews"][view]["byteStride"] = 4;
  b.doc()["accessors"].push_back(
      {{"bufferView", view}, {"componentType", 5121}, {"normalized", true}, {"count", 3}, {"type", "VEC2"}});
  const int uv = static_cast<int>(b.doc()["accessors"].size()) - 1;
  b.node({{"mesh", b.mesh({{{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}}})}});
  const Scene scene = loadGltf(b.write("texcoord"));
  ASSERT_EQ(scene.triangles.size(), 1u);
  const auto& uv0 = scene.triangles[0].uv0;
  EXPECT_DOUBLE_EQ(uv0[0].x, 0.0);
  EXPECT_DOUBLE_EQ(uv0[0].y, 1.0);          // 255 → 1
  EXPECT_DOUBLE_EQ(uv0[1].x, 128.0 / 255);  // c / 255
  EXPECT_DOUBLE_EQ(uv0[2].y, 1.0);
  EXPECT_TRUE(scene.primitives[0].has_texcoord0);
}

TEST(GltfImport, EmissionIsFactorTimesStrength) {
  GltfBuilder b;
  b.doc()["materials"] = json::array(
      {{{"name", "lamp"}, {"emissiveFactor", {0.5, 1.0, 0.25}},
        {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 40.0}}}}}},
       {{"name", "plain"}, {"emissiveFactor", {0.5, 1.0, 0.25}}, {"doubleSided", true},
        {"pbrMetallicRoughness", {{"baseColorFactor", {0.2, 0.4, 1.5, 1.0}}}}}});
  auto prim = trianglePrimitive(b);
  prim["material"] = 0;
  b.node({{"mesh", b.mesh({prim})}});
  const Scene scene = loadGltf(b.write("emission"));
  ASSERT_EQ(scene.materials.size(), 2u);
  expectNear(scene.materials[0].luminance, {20, 40, 10}, 1e-12);
  expectNear(scene.materials[1].luminance, {0.5, 1.0, 0.25}, 1e-12);
  EXPECT_TRUE(scene.materials[1].double_sided);
  expectNear(scene.materials[1].reflectance, {0.2, 0.4, 0.999}, 1e-12);  // clamped
  EXPECT_EQ(scene.materials[0].name, "lamp");
}

TEST(GltfImport, MissingMaterialGetsTheGltfDefaultClamped) {
  GltfBuilder b;
  b.node({{"mesh", b.mesh({trianglePrimitive(b)})}});
  const Scene scene = loadGltf(b.write("default_material"));
  ASSERT_EQ(scene.materials.size(), 1u);
  expectNear(scene.materials[0].reflectance, Vec3(0.999), 0.0);
  EXPECT_EQ(scene.triangles[0].material, 0u);
  EXPECT_EQ(scene.primitives[0].material, -1);
  EXPECT_FALSE(scene.warnings.empty());
}

// A stored (uncompressed) PNG: zlib with one raw deflate block, CRC and Adler by hand.
std::vector<unsigned char> pngOf(int w, int h, const std::vector<unsigned char>& rgb) {
  const auto crc = [](const std::vector<unsigned char>& data) {
    uint32_t c = 0xFFFFFFFFu;
    for (const unsigned char byte : data) {
      c ^= byte;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
  };
  const auto be32 = [](std::vector<unsigned char>& out, uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<unsigned char>(v >> s));
  };
  std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  const auto chunk = [&](const char* type, const std::vector<unsigned char>& body) {
    be32(png, static_cast<uint32_t>(body.size()));
    std::vector<unsigned char> typed(type, type + 4);
    typed.insert(typed.end(), body.begin(), body.end());
    png.insert(png.end(), typed.begin(), typed.end());
    be32(png, crc(typed));
  };
  std::vector<unsigned char> ihdr;
  be32(ihdr, static_cast<uint32_t>(w));
  be32(ihdr, static_cast<uint32_t>(h));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8-bit RGB
  chunk("IHDR", ihdr);
  std::vector<unsigned char> raw;
  for (int y = 0; y < h; ++y) {
    raw.push_back(0);  // filter: none
    raw.insert(raw.end(), rgb.begin() + y * w * 3, rgb.begin() + (y + 1) * w * 3);
  }
  std::vector<unsigned char> z = {0x78, 0x01, 0x01};
  const auto n = static_cast<uint16_t>(raw.size());
  z.insert(z.end(), {static_cast<unsigned char>(n), static_cast<unsigned char>(n >> 8),
                     static_cast<unsigned char>(~n), static_cast<unsigned char>(~n >> 8)});
  z.insert(z.end(), raw.begin(), raw.end());
  uint32_t a = 1, bsum = 0;
  for (const unsigned char byte : raw) {
    a = (a + byte) % 65521;
    bsum = (bsum + a) % 65521;
  }
  be32(z, (bsum << 16) | a);
  chunk("IDAT", z);
  chunk("IEND", {});
  return png;
}

TEST(GltfImport, BaseColourTextureMeanIsTakenInLinearLight) {
  GltfBuilder b;
  // Two pixels: sRGB 128 grey (linear 0.21586) and sRGB 255 red (linear 1, 0, 0).
  const auto png = pngOf(2, 1, {128, 128, 128, 255, 0, 0});
  b.doc()["images"] = json::array({{{"uri", "data:image/png;base64," + base64(png)}}});
  b.doc()["textures"] = json::array({{{"source", 0}}});
  b.doc()["materials"] = json::array(
      {{{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1.0}}, {"baseColorTexture", {{"index", 0}}}}}}});
  auto prim = trianglePrimitive(b);
  prim["material"] = 0;
  b.node({{"mesh", b.mesh({prim})}});
  const Scene scene = loadGltf(b.write("texture"));
  const double grey = std::pow((128.0 / 255 + 0.055) / 1.055, 2.4);
  expectNear(scene.materials[0].reflectance, 0.5 * Vec3((grey + 1) / 2, grey / 2, grey / 2), 1e-9);
}

TEST(GltfImport, PunctualLightsTakeTheNodeTransform) {
  GltfBuilder b;
  const double h = std::sqrt(0.5);
  b.doc()["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc()["extensions"] = {
      {"KHR_lights_punctual",
       {{"lights",
         {{{"type", "point"}, {"color", {1.0, 0.5, 0.25}}, {"intensity", 100.0}, {"range", 5.0}},
          {{"type", "spot"}, {"intensity", 300.0}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.6}}}},
          {{"type", "directional"}, {"intensity", 2.5}, {"name", "sun"}}}}}}};
  b.node({{"mesh", b.mesh({trianglePrimitive(b)})}});
  b.node({{"translation", {1, 2, 3}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  b.node({{"translation", {0, 4, 0}}, {"rotation", {-h, 0, 0, h}},  // −90° about X: −Z turns to −Y
          {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
  b.node({{"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}});
  const Scene scene = loadGltf(b.write("lights"));
  ASSERT_EQ(scene.lights.size(), 3u);
  const PunctualLight& point = scene.lights[0];
  EXPECT_EQ(point.type, LightType::point);
  expectNear(point.position, {1, 2, 3});
  expectNear(point.intensity, {100, 50, 25}, 1e-12);
  EXPECT_DOUBLE_EQ(point.range, 5.0);
  const PunctualLight& spot = scene.lights[1];
  EXPECT_EQ(spot.type, LightType::spot);
  expectNear(spot.position, {0, 4, 0});
  expectNear(spot.direction, {0, -1, 0});
  expectNear(spot.intensity, Vec3(300), 1e-12);
  EXPECT_DOUBLE_EQ(spot.inner_cone, 0.2);
  EXPECT_DOUBLE_EQ(spot.outer_cone, 0.6);
  EXPECT_EQ(spot.node, 2);
  const PunctualLight& sun = scene.lights[2];
  EXPECT_EQ(sun.type, LightType::directional);
  EXPECT_EQ(sun.name, "sun");
  expectNear(sun.direction, {0, 0, -1});
  expectNear(sun.intensity, Vec3(2.5), 1e-12);
}

// ---- EXT_lights_ies

const char* kIsotropicIes = "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3 1 1 2 0 0 0\n1 1 10\n0 90 180\n0\n100 100 100\n";

TEST(GltfImport, IesLightsFromAUriAndFromABufferView) {
  GltfBuilder b;
  const double h = std::sqrt(0.5);
  b.doc()["extensionsUsed"] = {"EXT_lights_ies", "KHR_lights_punctual"};
  b.doc()["extensions"] = {
      {"EXT_lights_ies", {{"lights", {{{"uri", "profiles/down%20light.ies"}},
                                      {{"bufferView", b.view(kIsotropicIes)}, {"mimeType", "application/x-ies-lm-63"}}}}}},
      {"KHR_lights_punctual", {{"lights", {{{"type", "point"}, {"intensity", 5.0}}}}}}};
  b.node({{"mesh", b.mesh({trianglePrimitive(b)})}});
  // Hung 3 m up, −90° about X (nadir down), with a multiplier and a colour.
  b.node({{"name", "downlight"}, {"translation", {0, 3, 0}}, {"rotation", {-h, 0, 0, h}},
          {"extensions", {{"EXT_lights_ies", {{"light", 0}, {"multiplier", 2.0}, {"color", {1.0, 0.5, 0.25}}}}}}});
  // Embedded profile on a node that also has a KHR point light (a fallback for other viewers).
  b.node({{"translation", {5, 1, 0}},
          {"extensions", {{"EXT_lights_ies", {{"light", 1}}}, {"KHR_lights_punctual", {{"light", 0}}}}}});
  const fs::path path = b.write("ies_lights");
  fs::create_directories(path.parent_path() / "profiles");
  std::ofstream(path.parent_path() / "profiles" / "down light.ies") << kIsotropicIes;
  const Scene scene = loadGltf(path);
  ASSERT_EQ(scene.lights.size(), 2u);
  const PunctualLight& down = scene.lights[0];
  EXPECT_EQ(down.type, LightType::photometric);
  EXPECT_EQ(down.name, "downlight");
  expectNear(down.position, {0, 3, 0});
  expectNear(down.direction, {0, -1, 0});  // nadir: the node's −Z
  expectNear(down.frame_x, {1, 0, 0});     // C0: the node's +X
  expectNear(down.intensity, {2.0, 1.0, 0.5}, 1e-12);
  ASSERT_NE(down.distribution, nullptr);
  EXPECT_NEAR(down.distribution->maxIntensity(), 100.0, 1e-12);
  const PunctualLight& embedded = scene.lights[1];
  EXPECT_EQ(embedded.type, LightType::photometric);  // the IES profile replaced the point light
  expectNear(embedded.position, {5, 1, 0});
  expectNear(embedded.intensity, Vec3(1.0), 1e-12);
  EXPECT_TRUE(std::any_of(scene.warnings.begin(), scene.warnings.end(),
                          [](const std::string& w) { return contains(w, "replaces it"); }));
  EXPECT_EQ(scene.nodes[1].name, "downlight");
}

TEST(GltfImport, BadIesLightsAreRefused) {
  auto scene = [](json lights, json node_ext, const std::string& name) {
    GltfBuilder b;
    b.doc()["extensions"] = {{"EXT_lights_ies", {{"lights", lights}}}};
    b.node({{"mesh", b.mesh({trianglePrimitive(b)})}});
    b.node({{"extensions", {{"EXT_lights_ies", node_ext}}}});
    return b.write(name);
  };
  EXPECT_TRUE(contains(refusal(scene({{{"uri", "../outside.ies"}}}, {{"light", 0}}, "ies_escape")), "leads outside the scene folder"));
  EXPECT_TRUE(contains(refusal(scene({{{"uri", "/etc/x.ies"}}}, {{"light", 0}}, "ies_absolute")), "is an absolute path"));
  EXPECT_TRUE(contains(refusal(scene({{{"uri", "missing.ies"}}}, {{"light", 0}}, "ies_missing")), "missing.ies"));
  EXPECT_TRUE(contains(refusal(scene({{{"uri", "a.ies"}}}, {{"light", 3}}, "ies_index")), "light 3 does not exist"));
  EXPECT_TRUE(contains(refusal(scene({{{"uri", "a.ies"}}}, {{"light", 0}, {"multiplier", -1}}, "ies_multiplier")),
                       "multiplier is negative"));
  EXPECT_TRUE(contains(refusal(scene({{{"bufferView", 0}}}, {{"light", 0}}, "ies_mime")), "mimeType"));
  // A bad profile inside the buffer names the glTF file and the element.
  GltfBuilder b;
  b.doc()["extensions"] = {{"EXT_lights_ies", {{"lights", {{{"bufferView", b.view("TILT=NONE\n1 2 3")}, {"mimeType", "application/x-ies-lm-63"}}}}}}};
  b.node({{"mesh", b.mesh({trianglePrimitive(b)})}});
  b.node({{"extensions", {{"EXT_lights_ies", {{"light", 0}}}}}});
  EXPECT_TRUE(contains(refusal(b.write("ies_bad_profile")), "#EXT_lights_ies.lights[0]"));
}

TEST(GltfImport, SpotConesOutOfOrderAreRefused) {
  GltfBuilder b;
  b.doc()["extensions"] = {{"KHR_lights_punctual",
                            {{"lights", {{{"type", "spot"}, {"spot", {{"innerConeAngle", 0.8}, {"outerConeAngle", 0.5}}}}}}}}};
  b.node({{"mesh", b.mesh({trianglePrimitive(b)})}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  EXPECT_TRUE(contains(refusal(b.write("spot_cones")), "lights[0]"));
}

TEST(GltfImport, PerspectiveCameraLooksDownMinusZ) {
  GltfBuilder b;
  b.doc()["cameras"] = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"aspectRatio", 1.5}, {"znear", 0.1}}}},
                                    {{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 10}}}}});
  b.node({{"mesh", b.mesh({trianglePrimitive(b)})}});
  b.node({{"camera", 0}, {"translation", {0, 1, 5}}, {"rotation", {0, 1, 0, 0}}});  // 180° about Y
  b.node({{"camera", 1}});
  const Scene scene = loadGltf(b.write("camera"));
  ASSERT_EQ(scene.cameras.size(), 1u);  // the orthographic one is skipped
  expectNear(scene.cameras[0].position, {0, 1, 5});
  expectNear(scene.cameras[0].forward, {0, 0, 1});
  expectNear(scene.cameras[0].up, {0, 1, 0});
  EXPECT_DOUBLE_EQ(scene.cameras[0].yfov, 0.5);
  EXPECT_DOUBLE_EQ(scene.cameras[0].aspect, 1.5);
  EXPECT_FALSE(scene.warnings.empty());
}

TEST(GltfImport, ExternalBufferInsideTheFolderLoads) {
  GltfBuilder b;
  b.node({{"mesh", b.mesh({trianglePrimitive(b)})}});
  json doc = b.doc();
  doc["buffers"] = json::array({{{"byteLength", b.bytes().size()}, {"uri", "mesh%20data.bin"}}});
  const fs::path dir = test::freshTempDir("gltf_import_external_ok");
  std::ofstream(dir / "mesh data.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(b.bytes().data()), static_cast<std::streamsize>(b.bytes().size()));
  std::ofstream(dir / "scene.gltf") << doc.dump();
  EXPECT_EQ(loadGltf(dir / "scene.gltf").triangles.size(), 1u);
}

class ExternalUri : public ::testing::TestWithParam<const char*> {};

TEST_P(ExternalUri, OutsideTheSceneFolderIsRefused) {
  GltfBuilder b;
  b.node({{"mesh", b.mesh({trianglePrimitive(b)})}});
  json doc = b.doc();
  doc["buffers"] = json::array({{{"byteLength", b.bytes().size()}, {"uri", GetParam()}}});
  const fs::path root = test::freshTempDir("gltf_import_escape");
  const fs::path dir = root / "scene";
  fs::create_directories(dir);
  // A real file where the escape would lead, so only the sandbox stops it.
  std::ofstream(root / "x.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(b.bytes().data()), static_cast<std::streamsize>(b.bytes().size()));
  fs::create_symlink(root / "x.bin", dir / "link.bin");
  std::ofstream(dir / "scene.gltf") << doc.dump();
  EXPECT_TRUE(contains(refusal(dir / "scene.gltf"), GetParam())) << "names the uri";
}

INSTANTIATE_TEST_SUITE_P(GltfImport, ExternalUri,
                         ::testing::Values("../x.bin", "/etc/passwd", "sub/../../x.bin", "%2E%2E/x.bin", "link.bin",
                                           "file:///etc/passwd"));

TEST(GltfImport, NonFiniteNumbersAreRefused) {
  {
    GltfBuilder b;  // 1e400 overflows to infinity: the nearest JSON gets to NaN
    b.node({{"mesh", b.mesh({trianglePrimitive(b)})}, {"translation", {0, 0, 0}}});
    std::string text = b.text();
    text.replace(text.find("\"translation\":[0,0,0]"), 21, "\"translation\":[1e400,0,0]");
    const fs::path path = test::freshTempDir("gltf_import_inf") / "scene.gltf";
    std::ofstream(path) << text;
    refusal(path);
  }
  {
    GltfBuilder b;  // a NaN in the position buffer
    b.node({{"mesh", b.mesh({{{"attributes", {{"POSITION", b.floats({0, 0, 0, 1, 0, 0, 0, NAN, 0}, "VEC3")}}}}})}});
    EXPECT_TRUE(contains(refusal(b.write("nan_position")), "accessors[0]"));
  }
  {
    GltfBuilder b;
    b.doc()["materials"] = json::array({{{"emissiveFactor", {1, 1, 1}},
                                         {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 1}}}}}}});
    auto prim = trianglePrimitive(b);
    prim["material"] = 0;
    b.node({{"mesh", b.mesh({prim})}});
    std::string text = b.text();
    text.replace(text.find("\"emissiveStrength\":1"), 20, "\"emissiveStrength\":-1e999");
    const fs::path path = test::freshTempDir("gltf_import_inf_strength") / "scene.gltf";
    std::ofstream(path) << text;
    refusal(path);
  }
}

TEST(GltfImport, AccessorPastItsBufferViewIsRefused) {
  GltfBuilder b;
  const int pos = b.floats(kTriangle, "VEC3");
  b.doc()["accessors"][pos]["count"] = 4;
  b.node({{"mesh", b.mesh({{{"attributes", {{"POSITION", pos}}}}})}});
  EXPECT_TRUE(contains(refusal(b.write("accessor_bounds")), "accessors[0]"));
}

TEST(GltfImport, IndexBeyondTheVerticesIsRefused) {
  GltfBuilder b;
  const int pos = b.floats(kTriangle, "VEC3");
  const int idx = b.indices({0, 1, 3});
  b.node({{"mesh", b.mesh({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}})}});
  EXPECT_TRUE(contains(refusal(b.write("index_bounds")), "accessors[1]"));
}

TEST(GltfImport, NodeCyclesAreRefused) {
  GltfBuilder b;
  const int mesh = b.mesh({trianglePrimitive(b)});
  b.node({{"mesh", mesh}, {"children", {1}}});
  b.doc()["nodes"].push_back({{"children", {0}}});
  EXPECT_TRUE(contains(refusal(b.write("cycle")), "nodes[0]"));
}

TEST(GltfImport, NoGeometryIsRefused) {
  GltfBuilder b;
  b.node({{"name", "empty"}});
  EXPECT_TRUE(contains(refusal(b.write("no_geometry")), "no geometry"));
}

TEST(GltfImport, FilesThatAreNotGltfAreRefused) {
  const fs::path dir = test::freshTempDir("gltf_import_not_gltf");
  std::vector<unsigned char> noise(4096);
  uint32_t state = 12345;
  for (auto& byte : noise) byte = static_cast<unsigned char>((state = state * 1664525u + 1013904223u) >> 24);
  std::ofstream(dir / "noise.glb", std::ios::binary).write(reinterpret_cast<const char*>(noise.data()), 4096);
  std::ofstream(dir / "notes.gltf") << "These are not the droids you are looking for.\n";
  std::ofstream(dir / "array.gltf") << "[1, 2, 3]";
  std::ofstream(dir / "truncated.gltf") << R"({"asset": {"version": "2.0"}, "nodes": [)";
  std::ofstream(dir / "magic.glb", std::ios::binary) << "glTF\x02\0\0\0garbage";
  for (const char* name : {"noise.glb", "notes.gltf", "array.gltf", "truncated.gltf", "magic.glb"}) {
    SCOPED_TRACE(name);
    refusal(dir / name);
  }
  EXPECT_TRUE(contains(refusal(dir / "notes.gltf"), "not a glTF file"));
  EXPECT_TRUE(contains(refusal(dir / "missing.gltf"), "does not exist"));
}

TEST(GltfImport, CornellBox) {
  const Scene scene = loadGltf(test::testData() / "scenes" / "cornell_box.gltf");
  ASSERT_EQ(scene.materials.size(), 4u);
  const auto light = std::find_if(scene.materials.begin(), scene.materials.end(),
                                  [](const Material& m) { return m.name == "light"; });
  ASSERT_NE(light, scene.materials.end());
  expectNear(light->luminance, Vec3(1.0, 0.78, 0.43) * 3000.0, 1e-9);
  expectNear(scene.materials[0].reflectance, {0.725, 0.71, 0.68}, 1e-12);
  ASSERT_EQ(scene.cameras.size(), 1u);
  expectNear(scene.cameras[0].position, {0.278, 0.273, -0.8});
  expectNear(scene.cameras[0].forward, {0, 0, 1});  // into the box
  EXPECT_GT(scene.triangles.size(), 30u);
  EXPECT_EQ(scene.input_triangles, scene.triangles.size());
  for (const Triangle& t : scene.triangles) EXPECT_EQ(t.material, scene.primitives[t.source].material_id);
}

TEST(GltfImport, Classroom) {
  const Scene scene = loadGltf(test::testData() / "scenes" / "classroom.glb");
  EXPECT_EQ(scene.input_triangles, 6276u);
  EXPECT_EQ(scene.triangles.size(), 6276u);
  EXPECT_EQ(scene.materials.size(), 6u);
  EXPECT_NEAR(luminance(scene.materials[5].luminance), 2148.0, 1.0);
}

}  // namespace
}  // namespace rad
