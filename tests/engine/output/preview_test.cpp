#include "engine/output/preview.h"
#include "engine/visibility/embree_scene.h"

#include "tests/engine/lightmap_test_scene.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <stb/stb_image.h>

#include <memory>

namespace rad {
namespace {

// A closed 2 m × 1 m × 1 m room, every wall facing inwards; the floor gets 100 lux, the
// ceiling 1 lux, the walls 10 lux.
test::LitScene closedRoom() {
  test::LitScene lit;
  lit.scene.materials = {Material{"white", Rgb(0.8), Rgb(0.0), false}};
  struct Wall {
    Vec3 origin, u, v;
    double lux;
  };
  const std::vector<Wall> walls{
      {Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(2, 0, 0), 100.0},  // floor, +y
      {Vec3(0, 1, 0), Vec3(2, 0, 0), Vec3(0, 0, 1), 1.0},    // ceiling, −y
      {Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), 10.0},   // x = 0, +x
      {Vec3(2, 0, 0), Vec3(0, 0, 1), Vec3(0, 1, 0), 10.0},   // x = 2, −x
      {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 1, 0), 10.0},   // z = 0, +z
      {Vec3(0, 0, 1), Vec3(0, 1, 0), Vec3(2, 0, 0), 10.0}};  // z = 1, −z
  for (const Wall& w : walls)
    lit.addSurface(lit.addQuad(w.origin, w.u, w.v, 0, 0), false, {Rgb(w.lux)});
  return lit;
}

struct Png {
  int width = 0, height = 0;
  std::unique_ptr<unsigned char, void (*)(void*)> pixels{nullptr, stbi_image_free};
  int at(int x, int y, int c) const { return pixels.get()[(y * width + x) * 3 + c]; }
};

Png readPng(const std::filesystem::path& path) {
  Png png;
  int channels = 0;
  png.pixels.reset(stbi_load(path.c_str(), &png.width, &png.height, &channels, 3));
  return png;
}

TEST(Preview, AutomaticCameraLooksAlongTheRoomFromInside) {
  const test::LitScene lit = closedRoom();
  const EmbreeScene embree(lit.scene, lit.polygons);
  const Camera cam = choosePreviewCamera(lit.scene, embree);
  EXPECT_NEAR(cam.position.x, 0.1, 1e-9);
  EXPECT_NEAR(cam.position.y, 0.5, 1e-9);
  EXPECT_NEAR(cam.forward.x, 1.0, 1e-9);

  const auto path = test::freshTempDir("preview-room") / "preview.png";
  renderPreview(lit.scene, lit.polygons, lit.solution, embree, std::nullopt, 48, 32, path);
  const Png png = readPng(path);
  ASSERT_NE(png.pixels, nullptr);
  ASSERT_EQ(png.width, 48);
  ASSERT_EQ(png.height, 32);
  int black = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 48; ++x) black += png.at(x, y, 0) == 0;
  EXPECT_EQ(black, 0);  // a closed room: every ray hits a lit wall
  // The floor (bottom rows, 100 lux) is brighter than the ceiling (top rows, 1 lux).
  EXPECT_GT(png.at(24, 31, 1), png.at(24, 0, 1) + 100);
}

TEST(Preview, ExposureMapsThe95thPercentileToNinetyPercent) {
  test::LitScene lit;
  lit.scene.materials = {Material{"grey", Rgb(0.5), Rgb(0.0), false},
                         Material{"lamp", Rgb(0.0), Rgb(1000.0), false}};
  lit.addSurface(lit.addQuad(Vec3(-1, 0, 1), Vec3(2, 0, 0), Vec3(0, 0, -2), 0, 0), false,
                 {Rgb(314.159)});
  const EmbreeScene embree(lit.scene, lit.polygons);
  Camera cam;
  cam.position = Vec3(0, 1, 0);
  cam.forward = Vec3(0, -1, 0);
  cam.up = Vec3(0, 0, -1);
  cam.yfov = 1.6;  // the quad fills the middle, the corners see the sky
  const auto path = test::freshTempDir("preview-quad") / "preview.png";
  const PreviewView view = renderPreview(lit.scene, lit.polygons, lit.solution, embree, cam, 40, 40, path);
  const Png png = readPng(path);
  ASSERT_NE(png.pixels, nullptr);
  // Uniform 50 cd/m² everywhere on the quad: the percentile is that value → 0.9 → sRGB 243.
  EXPECT_NEAR(png.at(20, 20, 0), 243, 2);
  // What report.json's "preview" says: the scale that took 50 cd/m² to 0.9, and the view.
  EXPECT_NEAR(view.exposure, 0.9 / (0.5 * 314.159 / 3.14159265358979), 1e-6);
  EXPECT_EQ(view.width, 40);
  EXPECT_EQ(view.height, 40);
  EXPECT_EQ(view.camera.position, cam.position);
  EXPECT_EQ(view.camera.yfov, cam.yfov);
  EXPECT_EQ(png.at(0, 0, 0), 0);

  const PreviewImage radiance = renderRadiance(lit.scene, lit.polygons, lit.solution, embree, cam, 8, 8);
  EXPECT_NEAR(radiance.radiance[4 * 8 + 4].g, 0.5 * 314.159 / 3.14159265358979, 1e-3);
}

}  // namespace
}  // namespace rad
