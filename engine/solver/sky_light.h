#pragma once
// Daylight from the CIE standard overcast sky, entering through whatever openings the scene has:
// stratified directions over the receiver's hemisphere, each with an occlusion ray.
#include "engine/scene/scene.h"
#include "engine/visibility/visibility.h"

namespace rad {

// Sky luminance (cd/m²) seen along the unit direction `towards_sky`; 0 at and below the horizon.
double skyLuminance(const OvercastSky& sky, const Vec3& towards_sky);

struct SkySample {
  Rgb irradiance{0.0};           // lux (white: the sky's luminance in every channel)
  // Σ of each visible direction's share of the irradiance times the direction: its length over
  // the irradiance is how much the light comes from one direction (directional lightmaps).
  Vec3 moment{0.0};
  double visible_fraction = 0.0;  // of the sampled directions above the horizon, those that reach the sky
  bool any_above_horizon = false;
};

// Irradiance at x on a surface of unit normal n. Deterministic: a cosine-weighted stratified
// grid of samples_per_axis² directions about n (midpoints of equal-solid-angle-×-cosine cells),
// so E = π/N Σ L(dᵢ) V(dᵢ); for an open horizontal point that is the (7/9) π L_z integral by a
// midpoint rule of 16 cells in sin² of the zenith angle, well within 0.1%.
SkySample skyIrradiance(const OvercastSky& sky, const Visibility& vis, const Vec3& x, const Vec3& n);

}  // namespace rad
