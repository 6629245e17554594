#include "engine/lighting/daylight_factor.h"

#include <algorithm>

namespace rad {

bool skyIsOnlyLight(const Scene& scene) {
  return scene.sky &&
         std::none_of(scene.lights.begin(), scene.lights.end(),
                      [](const PunctualLight& l) { return luminance(l.intensity) > 0.0; }) &&
         std::none_of(scene.materials.begin(), scene.materials.end(),
                      [](const Material& m) { return luminance(m.luminance) > 0.0; });
}

std::vector<double> daylightFactorPercent(std::span<const double> lux, const OvercastSky& sky) {
  const double outside = sky.horizontalIlluminance();
  std::vector<double> df(lux.size(), 0.0);
  if (outside > 0.0)
    std::transform(lux.begin(), lux.end(), df.begin(), [&](double e) { return 100.0 * e / outside; });
  return df;
}

}  // namespace rad
