#pragma once
// The solved radiosity: one surface per lit side of each polygon, each with its Haar (M1)
// element hierarchy over the polygon's frame.
#include "engine/core/types.h"
#include "engine/options.h"
#include "engine/scene/polygon.h"

#include <array>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace rad {

// One side of a polygon. A double-sided polygon has two surfaces that share the polygon's
// frame (same (s, t) parametrisation) and have opposite normals.
struct Surface {
  uint32_t polygon = 0;
  bool back = false;
  Vec3 normal{0.0, 0.0, 1.0};
  Rgb reflectance{0.0};
  Rgb exitance{0.0};  // emitted radiosity π·L (lm/m²)
  // The multiwavelet basis of this surface's hierarchy: the bake's, unless the glTF node's
  // region parameters ask for another.
  BasisKind basis = BasisKind::haar;
  // The region's `bake`: false surfaces are solved but get no lightmap chart.
  bool lightmap = true;
  // The oracle tolerance (fraction of the injected power) of transfers this surface receives:
  // its region's, else the bake's.
  double tolerance = BakeOptions{}.oracle_tolerance;
};

// A node of a surface's quadtree over frame coordinates [s0, s1] × [t0, t1]. The leaves
// hold the function; inner nodes hold the average over their leaves, weighted by the area
// inside the polygon.
struct Element {
  double s0 = 0.0, t0 = 0.0, s1 = 1.0, t1 = 1.0;
  int32_t first_child = -1;  // children are consecutive; -1 for a leaf
  int32_t child_count = 0;   // 4 (quadtree) or 2 (a strip cut across a thin element)
  double coverage = 1.0;     // fraction of the rectangle inside the polygon
  Rgb irradiance{0.0};       // E received, direct and indirect, lux (emission excluded)
  Rgb radiosity{0.0};        // B = π·L_e + ρ·E
  Rgb unshot{0.0};           // radiosity received but not yet shot
  Rgb gathered{0.0};         // irradiance deposited at this level during one shot

  bool isLeaf() const { return first_child < 0; }
  bool contains(double s, double t) const { return s >= s0 && s <= s1 && t >= t0 && t <= t1; }
};

static_assert(std::is_trivially_copyable_v<Element>, "elements are stored as raw bytes");

struct SurfaceHierarchy {
  std::vector<Element> elements;  // elements[0] is the root

  // The leaf holding frame point (s, t), clamped into the frame.
  const Element& leafAt(double s, double t) const;
  size_t leafCount() const;
};

struct Solution {
  std::vector<Surface> surfaces;
  std::vector<SurfaceHierarchy> hierarchies;  // one per surface
  // surface_of[polygon][side] is the surface index, or -1 when that side receives nothing
  // (the back of a single-sided polygon).
  std::vector<std::array<int32_t, 2>> surface_of;

  Rgb irradianceAt(uint32_t surface, double s, double t) const {
    return hierarchies[surface].leafAt(s, t).irradiance;
  }
};

}  // namespace rad
