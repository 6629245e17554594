#pragma once
// The imported scene: world-space triangles with their materials, lights and cameras.
// Immutable after import; every later stage reads it.
#include "engine/core/types.h"

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rad {

struct Material {
  std::string name;
  Rgb reflectance{0.0};  // diffuse: baseColorFactor × mean of the base colour texture
  Rgb luminance{0.0};    // emitted luminance in cd/m² (emissiveFactor × emissive strength)
  bool double_sided = false;
};

// One instance of a glTF mesh primitive under one node: the unit the output glb rebuilds.
struct SourcePrimitive {
  int node = -1;
  int mesh = -1;
  int primitive = -1;
  int material = -1;            // glTF material index, -1 for the default material
  uint32_t material_id = 0;     // index into Scene::materials
  uint32_t first_triangle = 0;  // range in Scene::triangles
  uint32_t triangle_count = 0;
  Mat4 world{1.0};
  bool has_normals = false;
  bool has_texcoord0 = false;
};

struct Triangle {
  std::array<Vec3, 3> p;        // world space, counter-clockwise seen from the front
  std::array<Vec3, 3> p_local;  // the node's local space, in the same vertex order
  std::array<Vec3, 3> n_local{};   // local normals when the primitive has NORMAL
  std::array<Vec2, 3> uv0{};       // TEXCOORD_0 when present
  uint32_t material = 0;        // index into Scene::materials
  uint32_t source = 0;          // index into Scene::primitives
  Vec3 normal() const { return glm::normalize(glm::cross(p[1] - p[0], p[2] - p[0])); }
  double area() const { return 0.5 * glm::length(glm::cross(p[1] - p[0], p[2] - p[0])); }
};

enum class LightType { point, spot, directional };

struct PunctualLight {
  std::string name;
  LightType type = LightType::point;
  Vec3 position{0.0};
  Vec3 direction{0.0, 0.0, -1.0};  // unit, the direction the light travels (node −Z)
  Rgb intensity{0.0};  // candela for point and spot, lux for directional (colour × intensity)
  double range = 0.0;  // 0: unlimited
  double inner_cone = 0.0;
  double outer_cone = 0.7853981633974483;
  int node = -1;
};

struct Camera {
  std::string name;
  Vec3 position{0.0};
  Vec3 forward{0.0, 0.0, -1.0};
  Vec3 up{0.0, 1.0, 0.0};
  double yfov = 0.8;
  double aspect = 1.0;
};

struct Scene {
  std::filesystem::path source;
  std::vector<Material> materials;
  std::vector<SourcePrimitive> primitives;
  std::vector<Triangle> triangles;
  std::vector<PunctualLight> lights;
  std::vector<Camera> cameras;
  std::vector<std::string> warnings;
  uint64_t input_triangles = 0;  // before degenerate triangles were dropped

  double diagonal() const;
};

}  // namespace rad
