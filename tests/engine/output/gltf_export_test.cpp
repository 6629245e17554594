#include "engine/output/gltf_export.h"

#include "engine/output/atlas.h"
#include "engine/output/exr_pages.h"
#include "engine/scene/gltf_import.h"
#include "engine/scene/tinygltf_base64.h"
#include "tests/engine/gltf_validator.h"
#include "tests/engine/lightmap_test_scene.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>

namespace rad {
namespace {

namespace fs = std::filesystem;
using test::expectValid;
using test::validate;

// ---- reading the output back --------------------------------------------------------

tinygltf::Model readGlb(const fs::path& path) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(
      [](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*,
         int, void*) { return true; },
      nullptr);
  tinygltf::Model model;
  std::string err, warn;
  EXPECT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path.string())) << err;
  return model;
}

template <int N>
std::vector<glm::vec<N, float>> readFloats(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors.at(accessor);
  const tinygltf::BufferView& v = m.bufferViews.at(a.bufferView);
  EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  std::vector<glm::vec<N, float>> out(a.count);
  std::memcpy(out.data(), m.buffers.at(v.buffer).data.data() + v.byteOffset + a.byteOffset,
              a.count * sizeof(float) * N);
  return out;
}

struct ExportCheck {
  size_t triangles = 0;
  size_t back_triangles = 0;
};

// Every triangle primitive has TEXCOORD_1 in [0, 1], and each triangle's lightmap texels
// land inside the chart of the surface it belongs to: the chart's polygon contains the
// triangle (plane and facing) and the chart is on the page the primitive's extras name.
ExportCheck checkLightmapUvs(const tinygltf::Model& m, const Scene& scene,
                             const std::vector<Polygon>& polygons, const Solution& solution,
                             const Atlas& atlas) {
  ExportCheck check;
  const double size = atlas.pageSize();
  for (size_t n = 0; n < m.nodes.size(); ++n) {
    if (m.nodes[n].mesh < 0) continue;
    Mat4 world(1.0);
    for (const SourcePrimitive& p : scene.primitives)
      if (p.node == int(n)) world = p.world;
    for (const tinygltf::Primitive& prim : m.meshes[m.nodes[n].mesh].primitives) {
      EXPECT_EQ(prim.mode, TINYGLTF_MODE_TRIANGLES);
      EXPECT_LT(prim.indices, 0);
      EXPECT_EQ(prim.attributes.count("TEXCOORD_1"), 1u);
      const auto pos = readFloats<3>(m, prim.attributes.at("POSITION"));
      const auto uv1 = readFloats<2>(m, prim.attributes.at("TEXCOORD_1"));
      EXPECT_EQ(pos.size(), uv1.size());
      EXPECT_EQ(pos.size() % 3, 0u);
      const tinygltf::Value& lm = prim.extras.Get("lightmap");
      EXPECT_TRUE(lm.IsObject());
      const int page = lm.Get("page").GetNumberAsInt();
      EXPECT_EQ(lm.Get("uri").Get<std::string>(), lightmapPageUri(page));
      EXPECT_EQ(lm.Get("texCoord").GetNumberAsInt(), 1);
      EXPECT_EQ(lm.Get("quantity").Get<std::string>(), kLightmapQuantity);
      for (size_t i = 0; i + 2 < pos.size(); i += 3) {
        glm::dvec2 centroid(0.0);
        std::array<Vec3, 3> p;
        for (int k = 0; k < 3; ++k) {
          EXPECT_GE(uv1[i + k].x, 0.0f);
          EXPECT_LE(uv1[i + k].x, 1.0f);
          EXPECT_GE(uv1[i + k].y, 0.0f);
          EXPECT_LE(uv1[i + k].y, 1.0f);
          centroid += glm::dvec2(uv1[i + k]) * size / 3.0;
          p[k] = Vec3(world * glm::dvec4(Vec3(pos[i + k]), 1.0));
        }
        const Vec3 mid = (p[0] + p[1] + p[2]) / 3.0;
        const Vec3 facing = glm::normalize(glm::cross(p[1] - p[0], p[2] - p[0]));
        const int tx = int(std::floor(centroid.x)), ty = int(std::floor(centroid.y));
        bool found = false;
        for (const Chart& c : atlas.charts()) {
          if (c.page != page || !c.containsTexel(tx, ty)) continue;
          const Surface& s = solution.surfaces[c.surface];
          const Polygon& poly = polygons[s.polygon];
          found = std::abs(glm::dot(poly.normal, mid) - poly.plane_d) < 1e-4 &&
                  glm::dot(facing, s.normal) > 0.99;
          check.back_triangles += found && s.back;
        }
        EXPECT_TRUE(found) << "triangle " << i / 3 << " of node " << n << " at texel " << tx
                           << "," << ty << " page " << page;
        ++check.triangles;
      }
    }
  }
  return check;
}

// ---- tests --------------------------------------------------------------------------

TEST(GlbExport, HandBuiltSceneIsValidAndSplitsTheDoubleSidedPanel) {
  REQUIRE_VALIDATOR();
  const test::LitScene lit = test::twoQuads();
  BakeOptions options;
  options.texel_size = 0.1;
  options.lightmap_page_size = 64;
  const Atlas atlas = Atlas::build(lit.polygons, lit.solution, options);
  const fs::path dir = test::freshTempDir("glb-hand");
  const auto pages = writeLightmapPages(lit.polygons, lit.solution, atlas, dir);
  const auto density = densityByRegion(atlas, lit.polygons, lit.solution, lit.scene.regions, options);
  const GlbExportStats stats =
      writeLightmappedGlb(lit.scene, lit.polygons, lit.solution, atlas, pages, density, dir / "scene.glb");
  EXPECT_EQ(stats.triangles, 6u);  // floor 2, panel front 2 and back 2
  EXPECT_EQ(stats.back_faces, 2u);
  expectValid(dir / "scene.glb");

  const tinygltf::Model m = readGlb(dir / "scene.glb");
  ASSERT_EQ(m.nodes.size(), 2u);
  ASSERT_EQ(m.meshes.size(), 2u);
  EXPECT_EQ(m.meshes[m.nodes[1].mesh].primitives.size(), 2u);  // front and back
  for (const tinygltf::Primitive& prim : m.meshes[m.nodes[1].mesh].primitives) {
    const tinygltf::Material& mat = m.materials.at(prim.material);
    EXPECT_FALSE(mat.doubleSided) << mat.name;
    EXPECT_NE(mat.name.find("panel"), std::string::npos);
    const auto normals = readFloats<3>(m, prim.attributes.at("NORMAL"));
    const auto pos = readFloats<3>(m, prim.attributes.at("POSITION"));
    const glm::vec3 face = glm::cross(pos[1] - pos[0], pos[2] - pos[0]);
    EXPECT_GT(glm::dot(face, normals[0]), 0.0f);  // winding agrees with the normals
  }
  const ExportCheck check = checkLightmapUvs(m, lit.scene, lit.polygons, lit.solution, atlas);
  EXPECT_EQ(check.triangles, 6u);
  EXPECT_EQ(check.back_triangles, 2u);
  EXPECT_TRUE(m.asset.extras.Get("lightmaps").IsObject());
  EXPECT_TRUE(fs::exists(dir / lightmapPageUri(0)));
}

// A plausible solution for an imported scene: every polygon's front lit uniformly, the
// back of double-sided polygons too.
Solution uniformSolution(const Scene& scene, const std::vector<Polygon>& polygons) {
  Solution s;
  for (uint32_t p = 0; p < polygons.size(); ++p) {
    s.surface_of.push_back({-1, -1});
    const int sides = scene.materials[polygons[p].material].double_sided ? 2 : 1;
    for (int side = 0; side < sides; ++side) {
      Surface surface;
      surface.polygon = p;
      surface.back = side == 1;
      surface.normal = side ? -polygons[p].normal : polygons[p].normal;
      s.surface_of[p][side] = int32_t(s.surfaces.size());
      s.surfaces.push_back(surface);
      SurfaceHierarchy h;
      h.elements.resize(1);
      h.elements[0].irradiance = Rgb(10.0 + p);
      s.hierarchies.push_back(h);
    }
  }
  return s;
}

struct Exported {
  Scene scene;
  std::vector<Polygon> polygons;
  Solution solution;
  Atlas atlas;
  std::vector<LightmapPageFiles> pages;
  std::vector<RegionDensity> density;
  GlbExportStats stats;
  tinygltf::Model model;
  fs::path dir;
};

void expectNearVec(const Vec3& a, const Vec3& b) {
  EXPECT_NEAR(a.x, b.x, 1e-9);
  EXPECT_NEAR(a.y, b.y, 1e-9);
  EXPECT_NEAR(a.z, b.z, 1e-9);
}

// Imports `source`, lights it uniformly, writes and validates scene.glb, reads it back.
Exported exportImported(const fs::path& source, const std::string& name) {
  Exported e;
  e.scene = loadGltf(source);
  e.polygons = mergeCoplanarTriangles(e.scene);
  e.solution = uniformSolution(e.scene, e.polygons);
  BakeOptions options;
  options.target_texels = 20000;
  options.lightmap_page_size = 256;
  e.atlas = Atlas::build(e.polygons, e.solution, options);
  const fs::path dir = test::freshTempDir(name);
  e.dir = dir;
  e.pages = writeLightmapPages(e.polygons, e.solution, e.atlas, dir);
  e.density = densityByRegion(e.atlas, e.polygons, e.solution, e.scene.regions, options);
  e.stats = writeLightmappedGlb(e.scene, e.polygons, e.solution, e.atlas, e.pages, e.density, dir / "scene.glb");
  expectValid(dir / "scene.glb");
  e.model = readGlb(dir / "scene.glb");
  return e;
}

TEST(GlbExport, CornellBoxKeepsNodesAndCamerasAndIsValid) {
  REQUIRE_VALIDATOR();
  const fs::path source = test::testData() / "scenes/cornell_box.gltf";
  ASSERT_TRUE(fs::exists(source));
  const Exported e = exportImported(source, "glb-cornell");
  EXPECT_EQ(e.stats.triangles, e.scene.triangles.size());
  const tinygltf::Model& m = e.model;
  ASSERT_EQ(m.nodes.size(), 2u);
  EXPECT_EQ(m.nodes[0].name, "geometry");
  EXPECT_EQ(m.nodes[1].name, "camera");
  EXPECT_EQ(m.nodes[1].camera, 0);
  EXPECT_EQ(m.nodes[1].rotation, (std::vector<double>{0.0, 1.0, 0.0, 0.0}));
  EXPECT_EQ(m.cameras.size(), 1u);
  EXPECT_EQ(m.materials.size(), 4u);
  EXPECT_TRUE(m.materials[3].extensions.count("KHR_materials_emissive_strength"));
  const ExportCheck check = checkLightmapUvs(m, e.scene, e.polygons, e.solution, e.atlas);
  EXPECT_EQ(check.triangles, e.scene.triangles.size());
}

// scene.glb sits in the output folder with buffers of its own: an IES profile the source
// references by a relative uri travels inside it as a data URI, and reads back the same.
TEST(GlbExport, IesProfilesAreEmbeddedAndReadBack) {
  REQUIRE_VALIDATOR();
  nlohmann::json doc;
  std::ifstream(test::testData() / "scenes/cornell_box.gltf") >> doc;
  doc["extensionsUsed"].push_back("EXT_lights_ies");
  doc["extensions"]["EXT_lights_ies"] = {{"lights", {{{"uri", "luminar.ies"}}}}};
  doc["nodes"].push_back({{"name", "lamp"}, {"translation", {0.278, 0.5, 0.28}}, {"extensions", {{"EXT_lights_ies", {{"light", 0}}}}}});
  doc["scenes"][0]["nodes"].push_back(doc["nodes"].size() - 1);
  const fs::path dir = test::freshTempDir("glb-ies-source");
  fs::copy_file(test::testData() / "photometry/ies/mgf_luminar.ies", dir / "luminar.ies");
  std::ofstream(dir / "scene.gltf") << doc.dump();
  const Exported e = exportImported(dir / "scene.gltf", "glb-ies");
  ASSERT_TRUE(e.model.extensions.count("EXT_lights_ies"));
  const std::string uri = e.model.extensions.at("EXT_lights_ies").Get("lights").Get(0).Get("uri").Get<std::string>();
  EXPECT_EQ(uri.rfind("data:application/x-ies-lm-63;base64,", 0), 0u) << uri.substr(0, 60);
  const Scene back = loadGltf(e.dir / "scene.glb");
  ASSERT_EQ(back.lights.size(), 1u);
  EXPECT_EQ(back.lights[0].type, LightType::photometric);
  EXPECT_DOUBLE_EQ(back.lights[0].distribution->integratedLumens(), e.scene.lights[0].distribution->integratedLumens());
  expectNearVec(back.lights[0].position, {0.278, 0.5, 0.28});
}

// The images of the source travel into scene.glb's buffer byte for byte, whether the source
// embedded them as a data URI or referenced a file beside it; the glb still validates.
TEST(GlbExport, SourceImagesAreCopiedByteForByte) {
  REQUIRE_VALIDATOR();
  // A 1 × 1 PNG, embedded and as a file.
  const std::string png_base64 =
      "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg==";
  const std::string png = tinygltf::base64_decode(png_base64);
  nlohmann::json doc;
  std::ifstream(test::testData() / "scenes/cornell_box.gltf") >> doc;
  doc["images"] = {{{"uri", "data:image/png;base64," + png_base64}}, {{"uri", "wall.png"}}};
  doc["samplers"] = {nlohmann::json::object()};
  doc["textures"] = {{{"source", 0}, {"sampler", 0}}, {{"source", 1}}};
  doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
  doc["materials"][1]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 1}};
  const fs::path dir = test::freshTempDir("glb-images-source");
  std::ofstream(dir / "wall.png", std::ios::binary) << png;
  std::ofstream(dir / "scene.gltf") << doc.dump();
  const Exported e = exportImported(dir / "scene.gltf", "glb-images");
  const tinygltf::Model& m = e.model;
  // The source's two images come first; after them, one external RGBM PNG per lightmap page.
  ASSERT_EQ(m.images.size(), 2u + e.pages.size());
  ASSERT_EQ(m.buffers.size(), 1u);
  for (size_t i = 2; i < m.images.size(); ++i) EXPECT_EQ(m.images[i].uri, e.pages[i - 2].encoded);
  for (const tinygltf::Image& image : std::vector(m.images.begin(), m.images.begin() + 2)) {
    EXPECT_TRUE(image.uri.empty());
    EXPECT_EQ(image.mimeType, "image/png");
    const tinygltf::BufferView& view = m.bufferViews.at(image.bufferView);
    const std::string bytes(m.buffers[0].data.begin() + long(view.byteOffset),
                            m.buffers[0].data.begin() + long(view.byteOffset + view.byteLength));
    EXPECT_EQ(bytes, png);
  }
  EXPECT_EQ(m.textures.size(), 2u + e.pages.size());
  EXPECT_EQ(m.materials.at(0).pbrMetallicRoughness.baseColorTexture.index, 0);
  EXPECT_EQ(m.materials.at(1).pbrMetallicRoughness.baseColorTexture.index, 1);
  const ExportCheck check = checkLightmapUvs(m, e.scene, e.polygons, e.solution, e.atlas);
  EXPECT_EQ(check.triangles, e.scene.triangles.size());
}

TEST(GlbExport, ClassroomGlbSplitsDoubleSidedMaterials) {
  REQUIRE_VALIDATOR();
  const fs::path source = test::testData() / "scenes/classroom.glb";
  ASSERT_TRUE(fs::exists(source));
  const Exported e = exportImported(source, "glb-classroom");
  EXPECT_GT(e.stats.back_faces, 0u);
  EXPECT_EQ(e.stats.triangles, e.scene.triangles.size() + e.stats.back_faces);
  for (const tinygltf::Mesh& mesh : e.model.meshes)
    for (const tinygltf::Primitive& prim : mesh.primitives) {
      ASSERT_GE(prim.material, 0);
      EXPECT_FALSE(e.model.materials[prim.material].doubleSided);
    }
  const ExportCheck check = checkLightmapUvs(e.model, e.scene, e.polygons, e.solution, e.atlas);
  EXPECT_EQ(check.triangles, e.stats.triangles);
  EXPECT_EQ(check.back_triangles, e.stats.back_faces);
}

TEST(GlbExport, ValidatorRejectsABrokenFile) {
  // The check above can fail: a glb with a bad accessor reference must report errors.
  REQUIRE_VALIDATOR();
  const fs::path dir = test::freshTempDir("glb-broken");
  tinygltf::Model model;
  model.asset.version = "2.0";
  tinygltf::Mesh mesh;
  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = 7;  // no such accessor
  mesh.primitives.push_back(prim);
  model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::TinyGLTF writer;
  ASSERT_TRUE(writer.WriteGltfSceneToFile(&model, (dir / "broken.glb").string(), false, true,
                                          false, true));
  const nlohmann::json report = validate(dir / "broken.glb");
  ASSERT_TRUE(report.is_object());
  EXPECT_GT(report["issues"]["numErrors"].get<int>(), 0);
}

}  // namespace
}  // namespace rad
