#pragma once
// Scenes built in code for the physics tests: quads, boxes and rooms with known answers.
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/mesh/hierarchy.h"
#include "engine/mesh/solution.h"

#include <numbers>
#include <vector>

namespace rad::test {

inline uint32_t addMaterial(Scene& scene, double reflectance, double luminance = 0.0,
                            bool double_sided = false) {
  Material m;
  m.name = "m" + std::to_string(scene.materials.size());
  m.reflectance = Rgb(reflectance);
  m.luminance = Rgb(luminance);
  m.double_sided = double_sided;
  scene.materials.push_back(m);
  return static_cast<uint32_t>(scene.materials.size() - 1);
}

// A quad a-b-c-d, counter-clockwise seen from its front, as two triangles.
inline void addQuad(Scene& scene, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                    uint32_t material) {
  if (scene.primitives.empty()) scene.primitives.push_back({});
  for (const auto& tri : {std::array<Vec3, 3>{a, b, c}, std::array<Vec3, 3>{a, c, d}}) {
    Triangle t;
    t.p = tri;
    t.p_local = tri;
    t.material = material;
    t.source = 0;
    scene.triangles.push_back(t);
  }
  scene.primitives[0].triangle_count = static_cast<uint32_t>(scene.triangles.size());
  scene.input_triangles = scene.triangles.size();
}

// An axis-aligned box [lo, hi] whose six faces look inwards, all of one material.
inline void addClosedBox(Scene& scene, const Vec3& lo, const Vec3& hi, uint32_t material) {
  const Vec3 p000(lo.x, lo.y, lo.z), p100(hi.x, lo.y, lo.z), p010(lo.x, hi.y, lo.z),
      p110(hi.x, hi.y, lo.z), p001(lo.x, lo.y, hi.z), p101(hi.x, lo.y, hi.z),
      p011(lo.x, hi.y, hi.z), p111(hi.x, hi.y, hi.z);
  addQuad(scene, p000, p001, p101, p100, material);  // floor y = lo, normal +y
  addQuad(scene, p010, p110, p111, p011, material);  // ceiling, normal −y
  addQuad(scene, p000, p100, p110, p010, material);  // z = lo, normal +z
  addQuad(scene, p001, p011, p111, p101, material);  // z = hi, normal −z
  addQuad(scene, p000, p010, p011, p001, material);  // x = lo, normal +x
  addQuad(scene, p100, p101, p111, p110, material);  // x = hi, normal −x
}

inline PunctualLight pointLight(const Vec3& position, double candela) {
  PunctualLight l;
  l.type = LightType::point;
  l.position = position;
  l.intensity = Rgb(candela);
  return l;
}

// Howell B-3 (corner formula): differential element below the corner of an a × b rectangle
// in a parallel plane at distance c.
inline double cornerFormFactor(double a, double b, double c) {
  const double x = a / c, y = b / c;
  const double sx = std::sqrt(1.0 + x * x), sy = std::sqrt(1.0 + y * y);
  return (x / sx * std::atan(y / sx) + y / sy * std::atan(x / sy)) / (2.0 * std::numbers::pi);
}

// Area-weighted mean illuminance (lux) over every leaf element of a solution: the mean surface
// illuminance of the closed-room flux balances.
inline double meanLeafLux(const Solution& s, const std::vector<Polygon>& polygons) {
  double sum = 0.0, area = 0.0;
  for (uint32_t i = 0; i < s.surfaces.size(); ++i) {
    const Frame& f = polygons[s.surfaces[i].polygon].frame;
    for (const Element& e : s.hierarchy(i)->elements)
      if (e.isLeaf()) {
        const double a = elementArea(f, e) * e.coverage;
        sum += a * luminance(e.irradiance);
        area += a;
      }
  }
  return sum / area;
}

}  // namespace rad::test
