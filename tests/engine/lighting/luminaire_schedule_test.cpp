// The luminaire schedule's rows: lights by type and flux, emissive surfaces by material with the
// flux a Lambertian emitter sends, π L A per emitting side.
#include "engine/lighting/luminaire_schedule.h"

#include "tests/engine/scene_fixtures.h"

#include <gtest/gtest.h>

#include <numbers>

namespace rad {
namespace {

TEST(LuminaireSchedule, ListsLightsAndEmissiveSurfacesWithTheirFlux) {
  Scene scene;
  const uint32_t wall = test::addMaterial(scene, 0.5);
  const uint32_t panel = test::addMaterial(scene, 0.0, 100.0);
  const uint32_t sheet = test::addMaterial(scene, 0.0, 50.0, /*double_sided=*/true);
  test::addQuad(scene, {0, 0, 0}, {4, 0, 0}, {4, 0, 4}, {0, 0, 4}, wall);
  // Two instances of a 1 m × 2 m panel (glTF primitives 1 and 2), one double-sided 1 m² sheet.
  for (const uint32_t source : {1u, 2u}) {
    test::addQuad(scene, {0, 3, 0}, {1, 3, 0}, {1, 3, 2}, {0, 3, 2}, panel);
    scene.triangles[scene.triangles.size() - 1].source = source;
    scene.triangles[scene.triangles.size() - 2].source = source;
  }
  test::addQuad(scene, {2, 1, 2}, {3, 1, 2}, {3, 2, 2}, {2, 2, 2}, sheet);
  scene.lights.push_back(test::pointLight({2, 2.5, 2}, 100.0));
  scene.lights.back().name = "downlight";
  scene.lights.push_back(test::pointLight({1, 2.5, 2}, 100.0));
  scene.lights.back().name = "downlight";

  const std::vector<LuminaireEntry> rows = luminaireSchedule(scene);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].kind, "point");
  EXPECT_EQ(rows[0].count, 2u);
  EXPECT_NEAR(*rows[0].luminaire_lumens, 4.0 * std::numbers::pi * 100.0, 1e-9);
  EXPECT_EQ(rows[1].kind, "emissive surface");
  EXPECT_EQ(rows[1].luminaire, scene.materials[panel].name);
  EXPECT_EQ(rows[1].count, 2u);
  EXPECT_NEAR(*rows[1].luminaire_lumens, std::numbers::pi * 100.0 * 2.0, 1e-9);
  EXPECT_FALSE(rows[1].lamp_lumens.has_value());
  EXPECT_EQ(rows[2].luminaire, scene.materials[sheet].name);
  EXPECT_EQ(rows[2].count, 1u);
  EXPECT_NEAR(*rows[2].luminaire_lumens, 2.0 * std::numbers::pi * 50.0 * 1.0, 1e-9);
}

}  // namespace
}  // namespace rad
