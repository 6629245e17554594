#include "engine/solver/sky_light.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rad {

double skyLuminance(const OvercastSky& sky, const Vec3& towards_sky) {
  const double sin_elevation = glm::dot(towards_sky, sky.up);
  if (sin_elevation <= 0.0) return 0.0;
  return sky.zenith_luminance * (1.0 + 2.0 * sin_elevation) / 3.0;
}

SkySample skyIrradiance(const OvercastSky& sky, const Visibility& vis, const Vec3& x, const Vec3& n) {
  const Vec3 a = glm::normalize(std::abs(n.x) > 0.9 ? glm::cross(n, Vec3(0, 1, 0)) : glm::cross(n, Vec3(1, 0, 0)));
  const Vec3 b = glm::cross(n, a);
  const int m = std::max(1, sky.samples_per_axis);
  const Vec3 from = x + vis.epsilon() * n;
  double sum = 0.0;
  Vec3 moment(0.0);
  int above = 0, visible = 0;
  for (int i = 0; i < m; ++i) {
    // u = sin² of the angle from the normal: equal steps in u are equal steps of projected solid angle.
    const double u = (i + 0.5) / m;
    const double sin_t = std::sqrt(u), cos_t = std::sqrt(1.0 - u);
    for (int j = 0; j < m; ++j) {
      const double phi = 2.0 * std::numbers::pi * (j + 0.5) / m;
      const Vec3 d = sin_t * std::cos(phi) * a + sin_t * std::sin(phi) * b + cos_t * n;
      const double l = skyLuminance(sky, d);
      if (l <= 0.0) continue;
      ++above;
      if (vis.occludedToward(from, d)) continue;
      ++visible;
      sum += l;
      moment += l * d;
    }
  }
  SkySample s;
  s.irradiance = Rgb(std::numbers::pi * sum / (static_cast<double>(m) * m));
  s.moment = std::numbers::pi * moment / (static_cast<double>(m) * m);
  s.any_above_horizon = above > 0;
  s.visible_fraction = above > 0 ? static_cast<double>(visible) / above : 0.0;
  return s;
}

}  // namespace rad
