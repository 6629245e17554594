#pragma once
// Irradiance at arbitrary points from the solved radiosity and the punctual lights: the
// `illuminance` query, the points file and the residual estimate read the solution through it.
#include "engine/kernel/light_irradiance.h"
#include "engine/mesh/solution.h"
#include "engine/options.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/visibility/visibility.h"

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace rad {

// The rays per axis of surfacesSeenFrom's grid (QueryScope::seen).
constexpr int kSeenRaysPerAxis = 64;

// What rays from x + eps·n over the hemisphere of n reach: the surfaces they hit (sorted, once
// each) and the box around their hit points (empty when every ray escapes).
struct SeenFromPoint {
  std::vector<uint32_t> surfaces;
  Vec3 box_min{std::numeric_limits<double>::infinity()};
  Vec3 box_max{-std::numeric_limits<double>::infinity()};
};
SeenFromPoint surfacesSeenFrom(const Solution& solution, const std::vector<Polygon>& polygons,
                               const Visibility& vis, const Vec3& x, const Vec3& n,
                               int rays_per_axis = kSeenRaysPerAxis);

// Irradiance (lux, RGB) at a point from the surfaces' radiosity and from the punctual lights:
// the `illuminance` query and the residual estimate share it.
struct IrradianceQuery {
  Vec3 x, n;  // the point and its unit normal
};
// At many points, in parallel: each surface's hierarchy is read once per 256 points, and one
// is held at a time (a paged bake's outputs); each point's value is the one it has alone.
std::vector<Rgb> irradianceAtPoints(const Scene& scene, const std::vector<Polygon>& polygons,
                                    const Solution& solution, const Visibility& vis,
                                    std::span<const IrradianceQuery> queries, bool include_lights = true,
                                    QueryScope scope = QueryScope::seen);
Rgb irradianceAtPoint(const Scene& scene, const std::vector<Polygon>& polygons,
                     const Solution& solution, const Visibility& vis, const Vec3& x,
                     const Vec3& n, bool include_lights = true, QueryScope scope = QueryScope::seen);

}  // namespace rad
