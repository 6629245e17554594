#pragma once
// The irradiance a punctual light (point, spot, directional; photometric or not) gives a point.
#include "engine/core/types.h"
#include "engine/scene/scene.h"
#include "engine/visibility/visibility.h"

namespace rad {

// Without shadows: the inverse-square law, the light's range window and the cosine at the point.
Rgb lightIrradianceUnshadowed(const PunctualLight& light, const Vec3& x, const Vec3& n);
// ... and with a shadow ray toward the light.
Rgb punctualIrradiance(const PunctualLight& light, const Visibility& vis, const Vec3& x,
                       const Vec3& n);


}  // namespace rad
