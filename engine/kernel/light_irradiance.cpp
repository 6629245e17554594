#include "engine/kernel/light_irradiance.h"

#include "engine/scene/luminaire.h"

#include <algorithm>
#include <cmath>

namespace rad {
namespace {

// glTF's KHR_lights_punctual range: the light fades to zero at `range` (none when 0).
double rangeWindow(const PunctualLight& light, double distance) {
  if (light.range <= 0.0) return 1.0;
  const double r = distance / light.range;
  return std::clamp(1.0 - r * r * r * r, 0.0, 1.0);
}

}  // namespace

Rgb lightIrradianceUnshadowed(const PunctualLight& light, const Vec3& x, const Vec3& n) {
  if (light.type == LightType::directional) {
    return light.intensity * std::max(0.0, -glm::dot(light.direction, n));
  }
  const Vec3 d = x - light.position;
  const double d2 = glm::dot(d, d);
  if (!(d2 > 0.0)) return Rgb(0.0);
  const double dist = std::sqrt(d2);
  const Vec3 dir = d / dist;
  const double cos_r = -glm::dot(n, dir);
  if (cos_r <= 0.0) return Rgb(0.0);
  return lightIntensityToward(light, dir) * (rangeWindow(light, dist) * cos_r / d2);
}

Rgb punctualIrradiance(const PunctualLight& light, const Visibility& vis, const Vec3& x,
                       const Vec3& n) {
  const Rgb e = lightIrradianceUnshadowed(light, x, n);
  if (e == Rgb(0.0)) return e;
  const Vec3 from = x + vis.epsilon() * n;
  const bool shadowed = light.type == LightType::directional ? vis.occludedToward(from, -light.direction)
                                                             : vis.occluded(from, light.position);
  return shadowed ? Rgb(0.0) : e;
}

}  // namespace rad
