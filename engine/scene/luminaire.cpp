#include "engine/scene/luminaire.h"

#include "engine/photometry/photometry_file.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

namespace rad {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double spotAttenuation(const PunctualLight& light, const Vec3& to_receiver) {
  const double cd = glm::dot(light.direction, to_receiver);
  const double cos_outer = std::cos(light.outer_cone);
  const double cos_inner = std::cos(light.inner_cone);
  const double scale = 1.0 / std::max(0.001, cos_inner - cos_outer);
  const double a = std::clamp((cd - cos_outer) * scale, 0.0, 1.0);
  return a * a;
}

// The cone about the light's direction holding every lit direction: [min, max] angles (rad).
std::pair<double, double> litCone(const PunctualLight& light) {
  if (light.type == LightType::spot) return {0.0, light.outer_cone};
  if (light.type == LightType::photometric && light.distribution)
    return {light.distribution->minAngleFromAxisDeg() * kDeg, light.distribution->maxAngleFromAxisDeg() * kDeg};
  return {0.0, std::numbers::pi};
}

}  // namespace

Rgb lightIntensityToward(const PunctualLight& light, const Vec3& to_receiver) {
  switch (light.type) {
    case LightType::spot: return light.intensity * spotAttenuation(light, to_receiver);
    case LightType::photometric: {
      if (!light.distribution) return Rgb(0.0);
      // World → luminaire frame: X and Y of the node, Z = −nadir.
      const Vec3 local(glm::dot(to_receiver, light.frame_x), glm::dot(to_receiver, light.frame_y),
                       -glm::dot(to_receiver, light.direction));
      return light.intensity * light.distribution->intensity(local);
    }
    default: return light.intensity;
  }
}

bool lightConeReaches(const PunctualLight& light, const Vec3& centre, double radius) {
  const auto [lo, hi] = litCone(light);
  if (lo <= 0.0 && hi >= std::numbers::pi) return true;
  const Vec3 d = centre - light.position;
  const double distance = glm::length(d);
  if (distance <= radius) return true;
  const double angle = std::acos(std::clamp(glm::dot(light.direction, d / distance), -1.0, 1.0));
  const double half_width = std::asin(std::min(1.0, radius / distance));
  return angle - half_width <= hi && angle + half_width >= lo;
}

PunctualLight photometricLight(std::string name, int node, const Mat4& world,
                               std::shared_ptr<const photometry::PhotometricDistribution> distribution,
                               const Rgb& colour, double multiplier, std::string source,
                               const std::string& element) {
  PunctualLight light;
  light.name = std::move(name);
  light.type = LightType::photometric;
  light.node = node;
  light.position = Vec3(world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
  const glm::dmat3 m(world);
  const Vec3 z = m * Vec3(0.0, 0.0, 1.0);
  const Vec3 x = m * Vec3(1.0, 0.0, 0.0);
  // Gram–Schmidt: a non-uniform scale may skew +X away from perpendicular to the nadir.
  const Vec3 x_perp = x - glm::dot(x, z) / glm::dot(z, z) * z;
  if (!(glm::length(z) > 0.0) || !(glm::length(x_perp) > 0.0) || !isFinite(z) || !isFinite(x_perp))
    throw InputError(element + ": the node transform collapses the luminaire frame");
  light.direction = -glm::normalize(z);
  light.frame_x = glm::normalize(x_perp);
  light.frame_y = glm::cross(-light.direction, light.frame_x);
  double tilt = 1.0;
  if (distribution->data().tilt) {
    const double angle = std::acos(std::clamp(-light.direction.y, -1.0, 1.0)) / kDeg;
    tilt = distribution->data().tilt->factorAt(angle);
  }
  light.intensity = colour * (multiplier * tilt);
  light.distribution = std::move(distribution);
  light.source = std::move(source);
  return light;
}

void attachLightFiles(Scene& scene, const std::vector<LightFile>& files) {
  for (const LightFile& f : files) {
    auto distribution = std::make_shared<const photometry::PhotometricDistribution>(photometry::loadPhotometry(f.file));
    bool found = false;
    for (size_t n = 0; n < scene.nodes.size(); ++n) {
      if (scene.nodes[n].name != f.node) continue;
      found = true;
      const auto existing = std::find_if(scene.lights.begin(), scene.lights.end(), [&](const PunctualLight& l) {
        return l.node == static_cast<int>(n) && l.type != LightType::directional;
      });
      // A punctual light's colour carries over; its intensity (cd) is the file's now.
      Rgb colour(1.0);
      if (existing != scene.lights.end()) {
        const double y = luminance(existing->intensity);
        colour = y > 0.0 && existing->type != LightType::photometric ? existing->intensity / y : Rgb(1.0);
      }
      PunctualLight light = photometricLight(f.node, static_cast<int>(n), scene.nodes[n].world, distribution, colour,
                                             1.0, f.file.string(), f.file.string() + ": node " + f.node);
      if (existing != scene.lights.end()) *existing = std::move(light);
      else scene.lights.push_back(std::move(light));
    }
    if (!found) throw InputError(scene.source.string() + ": light for node \"" + f.node + "\": no node has that name");
  }
}

}  // namespace rad

namespace rad {

OvercastSky overcastSky(double lux) {
  OvercastSky sky;
  sky.zenith_luminance = 9.0 * lux / (7.0 * std::numbers::pi);
  return sky;
}

bool lightCanReachSide(const PunctualLight& light, const Frame& f, const Vec3& normal) {
  if (light.type == LightType::directional) return glm::dot(light.direction, normal) < 0.0;
  // The light must be in front of the receiving side.
  if (glm::dot(normal, light.position - f.origin) <= 0.0) return false;
  const Vec3 centre = f.point(0.5, 0.5);
  // The frame's farthest corner from its centre: the diagonals are u + v and u − v.
  const double radius = 0.5 * std::max(glm::length(f.u + f.v), glm::length(f.u - f.v));
  const double distance = glm::length(centre - light.position);
  if (light.range > 0.0 && distance - radius > light.range) return false;
  return lightConeReaches(light, centre, radius);
}

}  // namespace rad
