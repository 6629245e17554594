// DirectPass against the inverse-square law: a point light of intensity I over a floor gives it
// E = I cos θ / d², so an element's mean irradiance is I Ω / A (Ω the element's solid angle
// seen from the light) and the floor receives I Ω_floor; an occluder takes I Ω_occluder of it
// and leaves its shadow black; a surface facing away receives nothing.
#include "engine/solver/direct_pass.h"

#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solver/solver_mesh_fixture.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rad {
namespace {

using test::addMaterial;
using test::addQuad;
using test::parallelogramSolidAngle;

constexpr double kCandela = 1000.0;
const Vec3 kLight(0.0, 2.0, 0.0);  // 2 m above the floor's centre

// A black 20 m × 20 m floor at y = 0 facing +y; returns its material.
uint32_t addFloor(Scene& scene) {
  const uint32_t m = addMaterial(scene, 0.0);
  addQuad(scene, {-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10}, m);
  return m;
}

// A horizontal quad x ∈ [x0, x1], z ∈ [z0, z1] at height y facing +y; returns its material.
uint32_t addUpQuad(Scene& scene, double x0, double x1, double z0, double z1, double y) {
  const uint32_t m = addMaterial(scene, 0.0);
  addQuad(scene, {x0, y, z0}, {x0, y, z1}, {x1, y, z1}, {x1, y, z0}, m);
  return m;
}

struct Leaf {
  const Element* e;
  Vec3 corner, u, v;  // the element's rectangle in world space
  Vec3 centre() const { return corner + 0.5 * (u + v); }
  double area() const { return glm::length(glm::cross(u, v)); }
  // I Ω / A: the exact mean of I cos θ / d² over the rectangle.
  double closedFormMean(const Vec3& light) const {
    return kCandela * parallelogramSolidAngle(light, corner, u, v) / area();
  }
  // The rectangle's extent along x and z (the floor's frame is the axis-aligned square).
  double xmin() const { return std::min({corner.x, corner.x + u.x, corner.x + v.x, corner.x + u.x + v.x}); }
  double xmax() const { return std::max({corner.x, corner.x + u.x, corner.x + v.x, corner.x + u.x + v.x}); }
  double zmin() const { return std::min({corner.z, corner.z + u.z, corner.z + v.z, corner.z + u.z + v.z}); }
  double zmax() const { return std::max({corner.z, corner.z + u.z, corner.z + v.z, corner.z + u.z + v.z}); }
};

std::vector<Leaf> leavesOf(const test::MeshScene& m, uint32_t surface) {
  const Frame& f = m.frameOf(surface);
  std::vector<Leaf> leaves;
  for (const Element& e : m.mesh->solution.hierarchies[surface].elements)
    if (e.isLeaf())
      leaves.push_back({&e, f.point(e.s0, e.t0), (e.s1 - e.s0) * f.u, (e.t1 - e.t0) * f.v});
  return leaves;
}

// Σ E A over the leaves (lm).
double receivedFlux(const std::vector<Leaf>& leaves) {
  double flux = 0.0;
  for (const Leaf& l : leaves) flux += luminance(l.e->irradiance) * l.area() * l.e->coverage;
  return flux;
}

// The floor seen from the light: four corner rectangles 10 m × 10 m at distance 2.
double floorSolidAngle() { return parallelogramSolidAngle(kLight, {-10, 0, -10}, {20, 0, 0}, {0, 0, 20}); }

TEST(DirectPass, PointLightOverAFloorFollowsTheInverseSquareCosineLaw) {
  Scene scene;
  const uint32_t floor_m = addFloor(scene);
  const uint32_t away_m = addUpQuad(scene, -1, 1, -1, 1, 4.0);  // above the light, facing up: away from it
  scene.lights.push_back(test::pointLight(kLight, kCandela));
  auto m = test::meshScene(std::move(scene));
  const uint32_t floor = m->surfaceOf(floor_m), away = m->surfaceOf(away_m);

  // One light; the floor faces it, the quad above it does not.
  EXPECT_EQ(DirectPass(*m->mesh).run(), 1u);

  const std::vector<Leaf> leaves = leavesOf(*m, floor);
  // At the nadir: E = I / h².
  const Vec2 st = m->frameOf(floor).local({0, 0, 0});
  const Element& nadir = m->hierarchy(floor).leafAt(st.x, st.y);
  EXPECT_NEAR(luminance(nadir.irradiance) / (kCandela / 4.0), 1.0, 0.03);
  // Every leaf within 3 m of the nadir: its mean is I Ω / A.
  size_t near = 0;
  for (const Leaf& l : leaves) {
    if (glm::length(l.centre()) > 3.0) continue;
    ++near;
    EXPECT_NEAR(luminance(l.e->irradiance) / l.closedFormMean(kLight), 1.0, 1e-3)
        << "leaf at " << l.centre().x << "," << l.centre().z;
  }
  EXPECT_GT(near, 16u);  // the pass refined where the light falls
  // Energy: the floor receives I Ω_floor.
  EXPECT_NEAR(receivedFlux(leaves) / (kCandela * floorSolidAngle()), 1.0, 2e-3);

  // The surface facing away: nothing, and nothing to reflect.
  for (const Element& e : m->hierarchy(away).elements) {
    EXPECT_EQ(luminance(e.irradiance), 0.0);
    EXPECT_EQ(luminance(e.radiosity), 0.0);
  }
}

TEST(DirectPass, AnOccluderLeavesItsShadowDarkAndTakesItsSolidAngle) {
  Scene scene;
  const uint32_t floor_m = addFloor(scene);
  // Half-way between the light and the floor: its shadow is twice its size, x ∈ [2, 3],
  // z ∈ [−0.5, 0.5].
  const uint32_t occluder_m = addUpQuad(scene, 1.0, 1.5, -0.25, 0.25, 1.0);
  scene.lights.push_back(test::pointLight(kLight, kCandela));
  auto m = test::meshScene(std::move(scene));
  const uint32_t floor = m->surfaceOf(floor_m), occluder = m->surfaceOf(occluder_m);

  // The floor and the occluder's top both face the light.
  EXPECT_EQ(DirectPass(*m->mesh).run(), 2u);

  const std::vector<Leaf> leaves = leavesOf(*m, floor);
  double dark_area = 0.0;
  size_t lit_beside = 0;
  for (const Leaf& l : leaves) {
    const bool inside = l.xmin() >= 2.0 && l.xmax() <= 3.0 && l.zmin() >= -0.5 && l.zmax() <= 0.5;
    const bool outside = l.xmax() <= 2.0 || l.xmin() >= 3.0 || l.zmax() <= -0.5 || l.zmin() >= 0.5;
    if (inside) {
      EXPECT_EQ(luminance(l.e->irradiance), 0.0) << "shadowed leaf at " << l.centre().x << "," << l.centre().z;
      dark_area += l.area();
    } else if (outside && glm::length(l.centre() - Vec3(2.5, 0, 0)) < 1.5) {
      // Lit, next to the shadow: the unblocked closed form.
      ++lit_beside;
      EXPECT_NEAR(luminance(l.e->irradiance) / l.closedFormMean(kLight), 1.0, 1e-3)
          << "lit leaf at " << l.centre().x << "," << l.centre().z;
    }
  }
  // Most of the 1 m² umbra is held by leaves wholly inside it (the rest by the edge's leaves).
  EXPECT_GT(dark_area, 0.6);
  EXPECT_GT(lit_beside, 8u);
  // Energy: the floor receives I (Ω_floor − Ω_occluder), the occluder's top I Ω_occluder.
  const double occluder_omega = parallelogramSolidAngle(kLight, {1.0, 1.0, -0.25}, {0.5, 0, 0}, {0, 0, 0.5});
  EXPECT_NEAR(receivedFlux(leaves) / (kCandela * (floorSolidAngle() - occluder_omega)), 1.0, 2e-3);
  EXPECT_NEAR(receivedFlux(leavesOf(*m, occluder)) / (kCandela * occluder_omega), 1.0, 2e-3);
}

// The pairs run() reports: each surface with each light it faces and can see. Two lights over
// the floor, a quad between them facing up (lit by the upper one only), and a sealed box whose
// inner faces some lights face but none can reach (culled by the lights' rays).
TEST(DirectPass, CountsTheSurfaceLightPairsThatFaceAndSeeEachOther) {
  Scene scene;
  const uint32_t floor_m = addFloor(scene);
  const uint32_t quad_m = addUpQuad(scene, -1, 1, -1, 1, 4.0);
  const uint32_t box_m = addMaterial(scene, 0.0);
  test::addClosedBox(scene, {6.0, 0.5, 6.0}, {7.0, 1.5, 7.0}, box_m);
  scene.lights.push_back(test::pointLight(kLight, kCandela));
  scene.lights.push_back(test::pointLight({0.0, 5.0, 0.0}, kCandela));
  auto m = test::meshScene(std::move(scene));
  ASSERT_EQ(m->mesh->solution.surfaces.size(), 8u);
  // floor × both lights, the quad × the upper light; none of the box's six inner faces.
  EXPECT_EQ(DirectPass(*m->mesh).run(), 3u);
  const uint32_t quad = m->surfaceOf(quad_m), floor = m->surfaceOf(floor_m);
  // The upper light on the quad's centre, 1 m below it: I / 1².
  const Vec2 st = m->frameOf(quad).local({0, 4, 0});
  EXPECT_NEAR(luminance(m->hierarchy(quad).leafAt(st.x, st.y).irradiance) / kCandela, 1.0, 0.03);
  // Inside the sealed box: dark.
  for (uint32_t s = 0; s < m->mesh->solution.surfaces.size(); ++s) {
    if (s == quad || s == floor) continue;
    for (const Element& e : m->hierarchy(s).elements) EXPECT_EQ(luminance(e.irradiance), 0.0) << "surface " << s;
  }
}

}  // namespace
}  // namespace rad
