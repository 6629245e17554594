#pragma once
// Small glTF rooms for the cases that go through the real importer (engine/scene/gltf_import.cpp)
// or the whole bake: a Scene built in code with tests/engine/scene_fixtures.h is written out as
// a glTF file with tests/engine/gltf_builder.h, so both paths see the same room.
#include "engine/scene/scene.h"
#include "tests/engine/gltf_builder.h"

#include <algorithm>
#include <map>
#include <string>
#include <vector>

namespace rad::test {

// `scene`'s triangles (one primitive per material, vertices unshared, as float32 like any
// exporter writes them), its materials (baseColorFactor = reflectance, emission as
// emissiveFactor 1 × KHR_materials_emissive_strength) and its point lights
// (KHR_lights_punctual) in a GltfBuilder, for a test to edit further or write.
inline GltfBuilder gltfRoom(const Scene& scene) {
  GltfBuilder b;
  json materials = json::array();
  for (const Material& m : scene.materials) {
    json mat = {{"name", m.name},
                {"doubleSided", m.double_sided},
                {"pbrMetallicRoughness",
                 {{"baseColorFactor", {m.reflectance.r, m.reflectance.g, m.reflectance.b, 1.0}},
                  {"metallicFactor", 0.0}}}};
    const double strength = std::max({m.luminance.r, m.luminance.g, m.luminance.b});
    if (strength > 0.0) {
      mat["emissiveFactor"] = {m.luminance.r / strength, m.luminance.g / strength, m.luminance.b / strength};
      mat["extensions"] = {{"KHR_materials_emissive_strength", {{"emissiveStrength", strength}}}};
    }
    materials.push_back(mat);
  }
  b.doc()["materials"] = materials;
  b.doc()["extensionsUsed"] = {"KHR_materials_emissive_strength", "KHR_lights_punctual"};

  std::map<uint32_t, std::vector<float>> positions;
  for (const Triangle& t : scene.triangles)
    for (const Vec3& p : t.p)
      for (int k = 0; k < 3; ++k) positions[t.material].push_back(static_cast<float>(p[k]));
  std::vector<json> primitives;
  for (const auto& [material, floats] : positions)
    primitives.push_back({{"attributes", {{"POSITION", b.floats(floats, "VEC3")}}}, {"material", material}});
  b.node({{"name", "room"}, {"mesh", b.mesh(primitives)}});

  json lights = json::array();
  for (const PunctualLight& l : scene.lights) {
    const double intensity = std::max({l.intensity.r, l.intensity.g, l.intensity.b});
    lights.push_back({{"type", "point"},
                      {"intensity", intensity},
                      {"color", {l.intensity.r / intensity, l.intensity.g / intensity, l.intensity.b / intensity}}});
    b.node({{"name", "light" + std::to_string(lights.size() - 1)},
            {"translation", {l.position.x, l.position.y, l.position.z}},
            {"extensions", {{"KHR_lights_punctual", {{"light", lights.size() - 1}}}}}});
  }
  if (!lights.empty()) b.doc()["extensions"] = {{"KHR_lights_punctual", {{"lights", lights}}}};
  return b;
}

// Writes `text` (a glTF document a test may have edited as text, e.g. a number JSON cannot
// hold) as DIR/scene.gltf in a fresh temp folder; returns its path.
inline fs::path writeGltfText(const std::string& text, const std::string& test) {
  const fs::path path = freshTempDir("stability_" + test) / "scene.gltf";
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

}  // namespace rad::test
