#pragma once
// What a lightmap texel (or a preview pixel) holds: the irradiance at a point of a surface.
//
// `element`: the solved element's function evaluated there. With the Haar basis every element
// is a flat block, and the quadratic basis creases where elements meet.
// `gathered` (the default): the direct light computed at the point itself, with shadow rays
// toward every punctual light, the sky and every emissive surface, plus the indirect light
// reconstructed continuously from the leaves: each leaf's mean irradiance less the mean of the
// same direct light over it is the value of the reflected light at the leaf's centroid (exactly,
// for light varying linearly), and a plane fitted by weighted least squares to the leaves within
// about a leaf of the point, their weights falling to zero with distance, gives its value at
// the point: continuous across elements, and linear up to the polygon's edges. Sharp shadows
// come from the rays, and no element shows.
// Contact: a point under touching geometry (a box on a floor, the ceiling above a light that
// hangs just below it) is closed, its rays meeting back faces; it gets no light, and a leaf's
// reflected light is its open part's (a leaf half under a box is not half as bright beside it).
// A leaf across a shadow boundary from the point counts only when the point sees its centroid.
#include "engine/core/types.h"
#include "engine/mesh/hierarchy.h"
#include "engine/mesh/solution.h"
#include "engine/options.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/solver/light_culling.h"
#include "engine/visibility/visibility.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace rad {

// One texel's place on its surface's frame: the point it stands for (inside the polygon) and,
// for the element method, its sub-samples inside the polygon.
struct TexelSite {
  Vec2 st{0.5};
  std::array<Vec2, 4> sub{};
  int sub_count = 0;
};

class TexelIrradiance {
 public:
  virtual ~TexelIrradiance() = default;
  // Irradiance (lux, RGB) at each site of one surface. Thread-safe.
  virtual std::vector<Rgb> evaluate(uint32_t surface, std::span<const TexelSite> sites) const = 0;
};

// The element function at each site: the mean over its sub-samples (the site's point without any).
class ElementTexels final : public TexelIrradiance {
 public:
  explicit ElementTexels(const Solution& solution) : solution_(solution) {}
  std::vector<Rgb> evaluate(uint32_t surface, std::span<const TexelSite> sites) const override;

 private:
  const Solution& solution_;
};

// The direct light at a point of a surface: the punctual lights that may reach the surface (the
// direct pass's culling), the sky, emissive surfaces (exitance × their visible form factor),
// each with its own shadow rays; the reflected part of an emitter's radiosity is indirect light.
class DirectLight {
 public:
  DirectLight(const Scene& scene, const std::vector<Polygon>& polygons, const Solution& solution,
              const Visibility& vis);
  // The punctual lights `at` looks at for points of `surface`.
  std::vector<ReachingLight> lightsReaching(uint32_t surface) const { return culling_.reaching(surface); }
  // With `moment`, also adds Σ of each light's irradiance (luminance) times the unit direction it
  // comes from (an emissive surface's toward the centre of each part the recursion evaluates).
  Rgb at(const Vec3& x, const Vec3& n, std::span<const ReachingLight> lights, Vec3* moment = nullptr) const;

 private:
  struct Emitter {
    Frame frame;
    Vec3 normal;
    Rgb exitance;
    Pieces pieces;
  };
  // `moment`, when given, gains each evaluated part's visible form factor times its direction.
  double emitterVisibleFormFactor(const Emitter& e, const Vec3& x, const Vec3& n, const FrameRect& r,
                                  const Pieces& pieces, int level, Vec3* moment) const;

  const Scene& scene_;
  const Visibility& vis_;
  LightCulling culling_;
  std::vector<Emitter> emitters_;
};

class GatheredTexels final : public TexelIrradiance {
 public:
  // Computes every leaf's indirect light, surface by surface (a paged hierarchy is read once);
  // with `directions`, also the direction it comes from (kIndirectRaysPerAxis² cosine rays from
  // each leaf to the surfaces' reflected light), for directions().
  GatheredTexels(const Scene& scene, const std::vector<Polygon>& polygons, const Solution& solution,
                 const Visibility& vis, bool directions = false);
  std::vector<Rgb> evaluate(uint32_t surface, std::span<const TexelSite> sites) const override;
  // The dominant direction of the light at each site, world space, with its length the light's
  // directionality: D = Σ E_j ω_j / Σ E_j over what arrives (luminance), |D| ≤ 1; 1 where one
  // light gives everything, 2/3 for a uniformly bright hemisphere; (0, 0, 0) where no light
  // arrives. Needs the `directions` constructor.
  std::vector<Vec3> directions(uint32_t surface, std::span<const TexelSite> sites) const;

 private:
  struct LeafLight {
    std::vector<glm::vec3> indirect;  // per element: the open part's reflected light (leaves)
    std::vector<float> open;          // per element: the share of its samples that are open
    std::vector<Vec2> centre;         // per element: the centroid of its open samples (frame)
    // per element, only with directions: the reflected light's Σ b ω / Σ b over its rays
    std::vector<glm::vec3> direction;
  };
  // The leaves around st a fit reads: each open leaf a 5 × 5 grid two leaves wide meets within
  // kFitRadius leaves of st (the point's own always), its centroid's offset in metres and its
  // weight (1 − d/R)².
  struct FitTaps {
    struct Tap {
      int32_t leaf;
      Vec2 d;
      double w;
    };
    std::array<Tap, 25> taps;
    int count = 0;
    int32_t own = 0;
  };
  FitTaps fitTaps(const SurfaceHierarchy& h, const LeafLight& leaves, const Frame& frame, const Vec2& st) const;
  // The reflected light's mean direction at st: the leaves' directions, weighted as reflectedAt.
  Vec3 indirectDirectionAt(const SurfaceHierarchy& h, const LeafLight& leaves, const Frame& frame,
                           const Vec2& st) const;
  glm::vec3 leafIndirectDirection(const Vec3& x, const Vec3& n) const;
  Rgb reflectedAt(const SurfaceHierarchy& h, const LeafLight& leaves, const Frame& frame, const Vec3& lift,
                  const Vec2& st) const;
  LeafLight leafIndirect(uint32_t surface) const;
  // What shading a site of one surface reads.
  struct SiteContext {
    const Surface& surface;
    const Frame& frame;
    const SurfaceHierarchy& h;
    const LeafLight& leaves;
    Vec3 lift;
    std::vector<ReachingLight> lights;
  };
  // `shade(context, x, st)` at each site the closure test leaves open, T(0) at the others.
  template <class T, class Shade>
  std::vector<T> perOpenSite(uint32_t surface, std::span<const TexelSite> sites, Shade shade) const;
  // Whether x is under touching geometry: half or more of 16 cosine rays meet back faces (one ray
  // along n first: where it meets a front face the point is open).
  bool closedAt(const Vec3& x, const Vec3& n) const;

  const std::vector<Polygon>& polygons_;
  const Solution& solution_;
  const Visibility& vis_;
  DirectLight direct_;
  bool with_directions_ = false;
  std::vector<LeafLight> leaves_;  // per surface
};

// A directional page's texels: 0.5 + 0.5 D per channel (D of GatheredTexels::directions), the
// encoding of Unity's directional lightmaps.
class DirectionTexels final : public TexelIrradiance {
 public:
  explicit DirectionTexels(const GatheredTexels& texels) : texels_(texels) {}
  std::vector<Rgb> evaluate(uint32_t surface, std::span<const TexelSite> sites) const override;

 private:
  const GatheredTexels& texels_;
};

std::unique_ptr<TexelIrradiance> makeTexelIrradiance(TexelMethod method, const Scene& scene,
                                                     const std::vector<Polygon>& polygons,
                                                     const Solution& solution, const Visibility& vis,
                                                     bool directions = false);

}  // namespace rad
