#pragma once
// The daylight factor: the illuminance a point receives from the CIE overcast sky (directly and
// by reflection) over what an unobstructed horizontal plane receives from the same sky at the
// same time, in percent. Only meaningful where the sky is the scene's only light.
#include "engine/scene/scene.h"

#include <span>
#include <vector>

namespace rad {

// The sky is the scene's only light: no punctual light with an intensity and no emissive material
// (a light group's scene keeps the others' lights at zero).
bool skyIsOnlyLight(const Scene& scene);

// 100 × E / E_outside for each value (E_outside = the sky's (7/9)·π·L_z).
std::vector<double> daylightFactorPercent(std::span<const double> lux, const OvercastSky& sky);

}  // namespace rad
