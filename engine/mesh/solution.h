#pragma once
// The solved radiosity: one surface per lit side of each polygon, each with its element
// hierarchy over the polygon's frame in the surface's multiwavelet basis (M1, M2 or M3).
#include "engine/core/types.h"
#include "engine/options.h"
#include "engine/scene/polygon.h"
#include "engine/mesh/basis.h"

#include <array>
#include <cstdint>
#include <memory>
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
// hold the function; inner nodes hold its projection onto their own basis (for Haar: the
// average over their leaves, weighted by the area inside the polygon). The Rgb fields are
// coefficient 0 (the mean) of each function; the higher coefficients of M2/M3 live in the
// hierarchy's side array, so the record stays trivially copyable and Haar pays nothing.
struct Element {
  double s0 = 0.0, t0 = 0.0, s1 = 1.0, t1 = 1.0;
  int32_t first_child = -1;  // children are consecutive; -1 for a leaf
  int32_t child_count = 0;   // 4 (quadtree or widthwise strips)
  double coverage = 1.0;     // fraction of the rectangle inside the polygon
  Rgb irradiance{0.0};       // E received, direct and indirect, lux (emission excluded)
  Rgb radiosity{0.0};        // B = π·L_e + ρ·E
  Rgb unshot{0.0};           // radiosity received but not yet shot
  Rgb gathered{0.0};         // irradiance deposited at this level during one shot

  bool isLeaf() const { return first_child < 0; }
  bool contains(double s, double t) const { return s >= s0 && s <= s1 && t >= t0 && t <= t1; }
};

static_assert(std::is_trivially_copyable_v<Element>, "elements are stored as raw bytes");

// The four functions an element carries.
enum class Field : int { irradiance = 0, radiosity = 1, unshot = 2, gathered = 3 };
constexpr int kFieldCount = 4;

// `E` is Element or const Element: the field, as mutable as the element.
template <class E>
auto& fieldOf(E& e, Field f) {
  switch (f) {
    case Field::irradiance: return e.irradiance;
    case Field::radiosity: return e.radiosity;
    case Field::unshot: return e.unshot;
    case Field::gathered: break;
  }
  return e.gathered;
}

struct SurfaceHierarchy {
  std::vector<Element> elements;  // elements[0] is the root
  BasisKind basis = BasisKind::haar;
  // Coefficients 1..n−1 of each element's four fields: (n − 1)·kFieldCount per element, field
  // by field. Empty for Haar.
  std::vector<Rgb> higher;
  // (1/|rect|)·∫ over the part of the rectangle inside the polygon of φ_k, k < n, per element:
  // what turns coefficients into flux on the real polygon. Empty for Haar (coverage is φ_0's).
  std::vector<double> moments;

  int functions() const { return basisSize(basis); }
  Coeffs coeffs(int32_t element, Field f) const;
  void setCoeffs(int32_t element, Field f, const Coeffs& c);
  void addCoeffs(int32_t element, Field f, const Coeffs& c);
  BasisValues momentsOf(int32_t element) const;
  // Appends the side data of a new element (zero coefficients, the given moments).
  void appendSide(const BasisValues& element_moments);

  // The leaf holding frame point (s, t), clamped into the frame.
  int32_t leafIndexAt(double s, double t) const;
  const Element& leafAt(double s, double t) const { return elements[leafIndexAt(s, t)]; }
  // A field's value at frame point (s, t): the leaf's polynomial there.
  Rgb valueAt(Field f, double s, double t) const;
  size_t leafCount() const;
};

// Where a paged solve's hierarchies are read back from once it has put them out of memory
// (hierarchy_pager.h). Thread-safe: the outputs read in parallel.
class PagedOutHierarchies {
 public:
  virtual ~PagedOutHierarchies() = default;
  virtual std::shared_ptr<const SurfaceHierarchy> read(uint32_t surface) const = 0;
  // What the outputs ask of every surface, kept when it was put out: no read needed.
  virtual Rgb meanRadiosity(uint32_t surface) const = 0;
  virtual size_t leafCount(uint32_t surface) const = 0;
};

struct Solution {
  std::vector<Surface> surfaces;
  // One per surface. Empty (no root) where a paged solve put it out to `paged_out`: read
  // through hierarchy(), not directly, once a solve has ended.
  std::vector<SurfaceHierarchy> hierarchies;
  std::shared_ptr<const PagedOutHierarchies> paged_out;
  // surface_of[polygon][side] is the surface index, or -1 when that side receives nothing
  // (the back of a single-sided polygon).
  std::vector<std::array<int32_t, 2>> surface_of;

  bool inMemory(uint32_t surface) const { return !paged_out || !hierarchies[surface].elements.empty(); }
  // Surface `surface`'s hierarchy, in memory or read back; hold the handle while reading it.
  std::shared_ptr<const SurfaceHierarchy> hierarchy(uint32_t surface) const {
    // In memory: a handle that owns nothing (the solution outlives its readers).
    if (inMemory(surface)) return {std::shared_ptr<const void>(), &hierarchies[surface]};
    return paged_out->read(surface);
  }
  Rgb meanRadiosity(uint32_t surface) const {
    return inMemory(surface) ? hierarchies[surface].elements[0].radiosity : paged_out->meanRadiosity(surface);
  }
  size_t leafCount(uint32_t surface) const {
    return inMemory(surface) ? hierarchies[surface].leafCount() : paged_out->leafCount(surface);
  }
  Rgb irradianceAt(uint32_t surface, double s, double t) const {
    return hierarchy(surface)->valueAt(Field::irradiance, s, t);
  }
};

}  // namespace rad
