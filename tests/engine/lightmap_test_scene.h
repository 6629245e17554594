#pragma once
// Small hand-built scenes for the lightmap, glb-export and preview tests: quads with their
// triangles, polygons (frame = the quad), and a Solution with chosen irradiance.
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/mesh/solution.h"

#include <glm/gtc/matrix_transform.hpp>

#include <array>
#include <vector>

namespace rad::test {

struct LitScene {
  Scene scene;
  std::vector<Polygon> polygons;
  Solution solution;

  // A quad origin + [0,1]²·(u, v) of `material` under `node` (with `world` from the node's
  // local space); its front faces along u × v. Returns the polygon index.
  uint32_t addQuad(const Vec3& origin, const Vec3& u, const Vec3& v, uint32_t material, int node,
                   const Mat4& world = Mat4(1.0)) {
    const Mat4 to_local = glm::inverse(world);
    const std::array<Vec2, 4> st{Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};
    const std::array<std::array<int, 3>, 2> corners{{{0, 1, 2}, {0, 2, 3}}};
    Polygon poly;
    poly.material = material;
    poly.frame = Frame{origin, u, v};
    poly.normal = poly.frame.normal();
    poly.plane_d = glm::dot(poly.normal, origin);
    poly.area = poly.frame.area();
    SourcePrimitive prim;
    prim.node = node;
    prim.mesh = node;
    prim.primitive = 0;
    prim.material = static_cast<int>(material);
    prim.material_id = material;
    prim.first_triangle = static_cast<uint32_t>(scene.triangles.size());
    prim.triangle_count = 2;
    prim.world = world;
    prim.has_normals = true;
    prim.has_texcoord0 = true;
    const Vec3 n_local = glm::normalize(Vec3(glm::transpose(world) * glm::dvec4(poly.normal, 0.0)));
    for (const auto& c : corners) {
      Triangle tri;
      std::array<Vec2, 3> local{};
      for (int k = 0; k < 3; ++k) {
        local[k] = st[c[k]];
        tri.p[k] = poly.frame.point(local[k].x, local[k].y);
        tri.p_local[k] = Vec3(to_local * glm::dvec4(tri.p[k], 1.0));
        tri.n_local[k] = n_local;
        tri.uv0[k] = local[k];
      }
      tri.material = material;
      tri.source = static_cast<uint32_t>(scene.primitives.size());
      poly.triangles.push_back(static_cast<uint32_t>(scene.triangles.size()));
      poly.local_tris.push_back(local);
      scene.triangles.push_back(tri);
    }
    scene.primitives.push_back(prim);
    polygons.push_back(poly);
    solution.surface_of.push_back({-1, -1});
    return static_cast<uint32_t>(polygons.size() - 1);
  }

  // Adds the surface for one side of `polygon`, with one leaf per entry of `quadrants`
  // (one entry: a single root leaf; four: quadrants (s low, t low), (s high, t low),
  // (s low, t high), (s high, t high)). Returns the surface index.
  uint32_t addSurface(uint32_t polygon, bool back, const std::vector<Rgb>& quadrants) {
    Surface s;
    s.polygon = polygon;
    s.back = back;
    s.normal = back ? -polygons[polygon].normal : polygons[polygon].normal;
    s.reflectance = scene.materials[polygons[polygon].material].reflectance;
    SurfaceHierarchy h;
    Element root;
    Rgb mean(0.0);
    for (const Rgb& q : quadrants) mean += q / double(quadrants.size());
    root.irradiance = mean;
    h.elements.push_back(root);
    if (quadrants.size() == 4) {
      h.elements[0].first_child = 1;
      h.elements[0].child_count = 4;
      for (int k = 0; k < 4; ++k) {
        Element e;
        e.s0 = (k % 2) * 0.5;
        e.s1 = e.s0 + 0.5;
        e.t0 = (k / 2) * 0.5;
        e.t1 = e.t0 + 0.5;
        e.irradiance = quadrants[k];
        h.elements.push_back(e);
      }
    }
    solution.surfaces.push_back(s);
    solution.hierarchies.push_back(h);
    const auto index = static_cast<uint32_t>(solution.surfaces.size() - 1);
    solution.surface_of[polygon][back ? 1 : 0] = static_cast<int32_t>(index);
    return index;
  }
};

// Two quads: a 2 m × 1 m single-sided floor (node 0, material 0, lit by quadrants) and a
// 1 m × 1 m double-sided panel (node 1 translated, material 1) lit differently on each side.
inline LitScene twoQuads() {
  LitScene lit;
  lit.scene.materials = {Material{"floor", Rgb(0.5), Rgb(0.0), false},
                         Material{"panel", Rgb(0.8, 0.7, 0.6), Rgb(0.0), true}};
  const uint32_t floor = lit.addQuad(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 0, -1), 0, 0);
  const Mat4 moved = glm::translate(Mat4(1.0), Vec3(0.5, 0.0, -2.0));
  const uint32_t panel = lit.addQuad(Vec3(0.5, 0, -2), Vec3(1, 0, 0), Vec3(0, 1, 0), 1, 1, moved);
  lit.addSurface(floor, false, {Rgb(100), Rgb(200), Rgb(300), Rgb(400)});
  lit.addSurface(panel, false, {Rgb(50, 40, 30)});
  lit.addSurface(panel, true, {Rgb(5, 4, 3)});
  return lit;
}

}  // namespace rad::test
