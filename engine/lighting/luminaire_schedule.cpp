#include "engine/lighting/luminaire_schedule.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <tuple>
#include <utility>

namespace rad {
namespace {

std::string luminaireName(const PunctualLight& light) {
  if (light.distribution)
    for (const auto& [key, value] : light.distribution->data().header)
      if ((key == "LUMINAIRE" || key == "luminaire name") && !value.empty()) return value;
  return light.name;
}

// What the light emits as the bake lights it; none for spots and directional lights, whose
// flux the schedule does not estimate.
std::optional<double> emittedLumens(const PunctualLight& light) {
  if (light.type == LightType::photometric && light.distribution)
    return light.distribution->integratedLumens() * luminance(light.intensity);
  if (light.type == LightType::point) return 4.0 * std::numbers::pi * luminance(light.intensity);
  return std::nullopt;
}

const char* kindName(LightType type) {
  switch (type) {
    case LightType::point: return "point";
    case LightType::spot: return "spot";
    case LightType::directional: return "directional";
    case LightType::photometric: return "photometric";
  }
  return "light";
}

std::optional<double> lampLumens(const PunctualLight& light) {
  if (!light.distribution || light.distribution->data().absolute) return std::nullopt;
  return light.distribution->data().lamp_lumens;
}

}  // namespace

std::vector<LuminaireEntry> luminaireSchedule(const Scene& scene) {
  // Lights of one file, luminaire, group and flux are one row, in the order first met.
  std::map<std::tuple<std::string, std::string, std::string, double>, size_t> rows;
  std::vector<LuminaireEntry> out;
  const auto add = [&](LuminaireEntry e) {
    const auto key = std::make_tuple(e.kind + "/" + e.file, e.luminaire, e.group,
                                     std::round(e.luminaire_lumens.value_or(-1.0) * 1e3));
    const auto [it, inserted] = rows.emplace(key, out.size());
    if (inserted)
      out.push_back(std::move(e));
    else
      ++out[it->second].count;
  };
  for (const PunctualLight& light : scene.lights)
    // The photometric file by name, as a schedule lists it (a job's full path is the server's).
    add({kindName(light.type), std::filesystem::path(light.source).filename().string(), luminaireName(light),
         lampLumens(light), emittedLumens(light), 1, light.group});
  // Each glTF primitive instance's emissive area, by material (a primitive has one; a scene built
  // in code may give its triangles several), in the order first met.
  std::map<std::pair<uint32_t, uint32_t>, size_t> emitter_of;
  std::vector<std::pair<uint32_t, double>> emitters;  // material, area
  for (const Triangle& t : scene.triangles) {
    if (t.material >= scene.materials.size() || !(luminance(scene.materials[t.material].luminance) > 0.0)) continue;
    const auto [it, inserted] = emitter_of.emplace(std::make_pair(t.source, t.material), emitters.size());
    if (inserted) emitters.push_back({t.material, 0.0});
    emitters[it->second].second += t.area();
  }
  // A Lambertian emitter of luminance L and area A sends π L A from each side that emits.
  for (const auto& [material, area] : emitters) {
    const Material& m = scene.materials[material];
    const double sides = m.double_sided ? 2.0 : 1.0;
    add({"emissive surface", "", m.name, std::nullopt, std::numbers::pi * luminance(m.luminance) * area * sides, 1, ""});
  }
  return out;
}

}  // namespace rad
