#pragma once
// The imported scene: world-space triangles with their materials, lights and cameras.
// Immutable after import; every later stage reads it.
#include "engine/core/types.h"
#include "engine/options.h"
#include "engine/photometry/distribution.h"

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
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

// Region parameters of a glTF node's extras {"radiosity": {...}}, inherited down the node
// tree with nearer nodes overriding (the seed's property nodes). Region 0 is the default: no
// node set anything.
struct Region {
  std::string node;                 // the node that set them, for reports ("" for region 0)
  std::optional<double> tolerance;  // the oracle tolerance of receivers here (else the bake's)
  std::optional<BasisKind> basis;   // the basis of surfaces here (else the bake's)
  bool bake = true;                 // false: solved, lit and lighting, but given no lightmap
  std::optional<double> texel_density;  // lightmap texels per metre here (else the bake's)
  std::optional<std::string> room;      // the floors here belong to the room of this name
  std::optional<std::string> group;     // the lights here belong to this circuit or group
};

struct Triangle {
  std::array<Vec3, 3> p;        // world space, counter-clockwise seen from the front
  std::array<Vec3, 3> p_local;  // the node's local space, in the same vertex order
  std::array<Vec3, 3> n_local{};   // local normals when the primitive has NORMAL
  std::array<Vec2, 3> uv0{};       // TEXCOORD_0 when present
  uint32_t material = 0;        // index into Scene::materials
  uint32_t source = 0;          // index into Scene::primitives
  uint32_t region = 0;          // index into Scene::regions
  Vec3 normal() const { return glm::normalize(glm::cross(p[1] - p[0], p[2] - p[0])); }
  double area() const { return 0.5 * glm::length(glm::cross(p[1] - p[0], p[2] - p[0])); }
};

// photometric: a point luminaire whose intensity comes from a goniophotometric file (IES,
// EULUMDAT), oriented by its node: nadir along the node's −Z, plane C0 along its +X (see
// engine/photometry/distribution.h).
enum class LightType { point, spot, directional, photometric };

struct PunctualLight {
  std::string name;
  LightType type = LightType::point;
  Vec3 position{0.0};
  Vec3 direction{0.0, 0.0, -1.0};  // unit, the direction the light travels (node −Z)
  // candela for point and spot, lux for directional (colour × intensity); for photometric
  // lights a factor (colour × multiplier × tilt factor) on the distribution's candela.
  Rgb intensity{0.0};
  double range = 0.0;  // 0: unlimited
  double inner_cone = 0.0;
  double outer_cone = 0.7853981633974483;
  int node = -1;
  // Photometric lights: the distribution and the node's +X and +Y in world space (unit,
  // orthogonal to `direction`), which carry the luminaire frame.
  std::shared_ptr<const photometry::PhotometricDistribution> distribution;
  Vec3 frame_x{1.0, 0.0, 0.0};
  Vec3 frame_y{0.0, 1.0, 0.0};
  std::string source;  // the photometric file, for reports
  std::string group;   // its node's circuit or group (extras.radiosity.group), "" if none
};

// The CIE standard overcast sky: L(θ) = L_z (1 + 2 sin θ) / 3 above the horizon (θ the
// elevation, up is glTF +Y), none below. An unobstructed horizontal plane receives
// E_h = (7/9) π L_z.
struct OvercastSky {
  double zenith_luminance = 0.0;  // cd/m²
  Vec3 up{0.0, 1.0, 0.0};
  int samples_per_axis = 16;  // stratified directions per receiver point: this squared
  double horizontalIlluminance() const;
};

// A glTF node, for what refers to nodes by name (`--light NODE=FILE`).
struct SceneNode {
  std::string name;
  Mat4 world{1.0};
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
  std::optional<OvercastSky> sky;
  std::vector<SceneNode> nodes;  // every node of the imported scene, by glTF index
  std::vector<Camera> cameras;
  std::vector<Region> regions{Region{}};
  std::vector<UserGrid> grids;  // calculation grids from node extras (source "gltf")  // [0] the default; one more per node with region extras
  std::vector<std::string> warnings;
  uint64_t input_triangles = 0;  // before degenerate triangles were dropped

  double diagonal() const;
};

}  // namespace rad
