#include "engine/solver/light_culling.h"

#include "engine/core/sampling.h"
#include "engine/mesh/surfaces_at.h"
#include "engine/scene/luminaire.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace rad {
namespace {

// Rays each punctual light casts over the sphere to find the surfaces it can see, and how many
// of their solid angles a surface must fill for one that none of them met to count as hidden.
constexpr int kLightRays = 16384;
constexpr double kHiddenSolidAngleRays = 16.0;
constexpr double kCornerInset = 0.01;

}  // namespace

LightCulling::LightCulling(const Scene& scene, const std::vector<Polygon>& polygons, const Solution& solution,
                           const Visibility& vis)
    : scene_(scene), polygons_(polygons), solution_(solution), vis_(vis), hit_by_(scene.lights.size()),
      bounds_(solution.surfaces.size()) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, scene.lights.size(), 1), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t li = range.begin(); li != range.end(); ++li)
      if (scene.lights[li].type != LightType::directional) hit_by_[li] = surfacesLightRaysHit(scene.lights[li]);
  });
  // Each surface's area-weighted centre and the radius about it that holds every vertex.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, bounds_.size()), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t si = range.begin(); si != range.end(); ++si) {
      const Polygon& p = polygons.at(solution.surfaces[si].polygon);
      Bounds& b = bounds_[si];
      double area = 0.0;
      for (uint32_t ti : p.triangles) {
        const Triangle& t = scene.triangles[ti];
        b.centre += t.area() * (t.p[0] + t.p[1] + t.p[2]) / 3.0;
        area += t.area();
      }
      if (area > 0.0) b.centre /= area;
      for (uint32_t ti : p.triangles)
        for (const Vec3& v : scene.triangles[ti].p) b.radius = std::max(b.radius, glm::length(v - b.centre));
    }
  });
}

std::vector<uint32_t> LightCulling::surfacesLightRaysHit(const PunctualLight& light) const {
  std::vector<uint32_t> hit;
  for (int k = 0; k < kLightRays; ++k) {
    const uint64_t i = static_cast<uint64_t>(k) + 1;
    const double z = 1.0 - 2.0 * radicalInverse(i, 2), phi = 2.0 * std::numbers::pi * radicalInverse(i, 3);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Vec3 dir(r * std::cos(phi), r * std::sin(phi), z);
    if (const auto h = vis_.intersect(light.position, dir, vis_.epsilon(), std::numeric_limits<double>::infinity()))
      appendSurfacesAt(solution_, polygons_, *h, hit);
  }
  std::sort(hit.begin(), hit.end());
  hit.erase(std::unique(hit.begin(), hit.end()), hit.end());
  return hit;
}

// A small surface the light's rays missed is hidden only when the shadow rays to its centre and
// to each of its vertices (drawn 1% toward the centre) are all blocked: the centre's alone lost
// the light of housings and sills half in shadow (tens of lux on a building's small parts).
bool LightCulling::hiddenAtCentreAndCorners(const Vec3& light, uint32_t surface) const {
  const Surface& s = solution_.surfaces[surface];
  const Vec3 lift = vis_.epsilon() * s.normal;
  const Vec3 centre = bounds_[surface].centre;
  if (!vis_.occluded(light, centre + lift)) return false;
  for (uint32_t ti : polygons_.at(s.polygon).triangles)
    for (const Vec3& v : scene_.triangles[ti].p)
      if (!vis_.occluded(light, v + kCornerInset * (centre - v) + lift)) return false;
  return true;
}

std::vector<ReachingLight> LightCulling::reaching(uint32_t surface) const {
  const Surface& s = solution_.surfaces[surface];
  const Polygon& polygon = polygons_.at(s.polygon);
  const Bounds& b = bounds_[surface];
  std::vector<ReachingLight> out;
  for (size_t li = 0; li < scene_.lights.size(); ++li) {
    const PunctualLight& light = scene_.lights[li];
    if (!lightCanReachSide(light, polygon.frame, s.normal)) continue;
    const bool hit = light.type == LightType::directional ||
                     std::binary_search(hit_by_[li].begin(), hit_by_[li].end(), surface);
    if (!hit) {
      // Farther than twice its radius the surface lies in a cone of 30° about its centre's
      // direction, and area × cos / d² stands for its solid angle.
      const Vec3 to = b.centre - light.position;
      const double d = glm::length(to);
      const bool far = d > 2.0 * b.radius;
      const bool fills_many_rays =
          polygon.area * std::abs(glm::dot(s.normal, to)) / (d * d * d) > kHiddenSolidAngleRays * 4.0 * std::numbers::pi / kLightRays;
      if (far && (fills_many_rays || hiddenAtCentreAndCorners(light.position, surface))) continue;
    }
    out.push_back({static_cast<uint32_t>(li), hit});
  }
  return out;
}

}  // namespace rad
