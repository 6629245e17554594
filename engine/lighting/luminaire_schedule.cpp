#include "engine/lighting/luminaire_schedule.h"

#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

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

std::optional<double> lampLumens(const PunctualLight& light) {
  if (!light.distribution || light.distribution->data().absolute) return std::nullopt;
  return light.distribution->data().lamp_lumens;
}

}  // namespace

std::vector<LuminaireEntry> luminaireSchedule(const Scene& scene) {
  // Lights of one file, luminaire, group and flux are one row, in the order first met.
  std::map<std::tuple<std::string, std::string, std::string, double>, size_t> rows;
  std::vector<LuminaireEntry> out;
  for (const PunctualLight& light : scene.lights) {
    LuminaireEntry e{light.source, luminaireName(light), lampLumens(light), emittedLumens(light), 1, light.group};
    const auto key = std::make_tuple(e.file, e.luminaire, e.group, std::round(e.luminaire_lumens.value_or(-1.0) * 1e3));
    const auto [it, inserted] = rows.emplace(key, out.size());
    if (inserted)
      out.push_back(std::move(e));
    else
      ++out[it->second].count;
  }
  return out;
}

}  // namespace rad
