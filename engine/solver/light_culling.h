#pragma once
// Which punctual lights can reach which surface, found by each light's own rays: in a building
// a surface sees the luminaires of its room, and looking at the others (their shadow rays, at
// every quadrature point, probe and texel) was most of the direct light's cost.
#include "engine/mesh/solution.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/visibility/visibility.h"

#include <cstdint>
#include <vector>

namespace rad {

// A light that may reach a surface; `hit`: one of its own rays met the surface (a surface no ray
// met is looked at only where it is near the light or small).
struct ReachingLight {
  uint32_t light = 0;
  bool hit = true;
};

class LightCulling {
 public:
  // Casts each point or spot light's rays over the sphere (in parallel); directional lights
  // reach every surface that faces them.
  LightCulling(const Scene& scene, const std::vector<Polygon>& polygons, const Solution& solution,
               const Visibility& vis);

  // The lights that may reach `surface`, ascending: those that can reach its side
  // (lightCanReachSide) less those its rays show to be hidden: far from the light and missed by
  // every ray, and either large enough for them to have met it or with the shadow rays to its
  // centre and its corners blocked. Conservative where the rays are: a surface they missed
  // still counts when it is near. Thread-safe.
  std::vector<ReachingLight> reaching(uint32_t surface) const;

 private:
  struct Bounds {
    Vec3 centre{0.0};
    double radius = 0.0;
  };
  std::vector<uint32_t> surfacesLightRaysHit(const PunctualLight& light) const;
  bool hiddenAtCentreAndCorners(const Vec3& light, uint32_t surface) const;

  const Scene& scene_;
  const std::vector<Polygon>& polygons_;
  const Solution& solution_;
  const Visibility& vis_;
  std::vector<std::vector<uint32_t>> hit_by_;  // per light: the surfaces its rays first met, ascending
  std::vector<Bounds> bounds_;                 // per surface
};

}  // namespace rad
