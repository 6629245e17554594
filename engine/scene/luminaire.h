#pragma once
// Luminaires: what a light sends towards a direction, where it can reach, and photometric
// files attached to scene nodes (EXT_lights_ies, `--light NODE=FILE`, the job spec's `lights`).
#include "engine/options.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"

#include <filesystem>
#include <string>
#include <vector>

namespace rad {

// Intensity (cd, RGB) a point, spot or photometric light sends along the unit world direction
// `to_receiver` (from the light towards the receiver). Spot lights: the KHR_lights_punctual
// cone falloff; photometric lights: the distribution in the node's frame. Not for directional.
Rgb lightIntensityToward(const PunctualLight& light, const Vec3& to_receiver);

// False only when no direction from the light into the sphere (centre, radius) carries light:
// the spot cone, or the cone of the distribution's nonzero directions about its nadir.
bool lightConeReaches(const PunctualLight& light, const Vec3& centre, double radius);

// False when the light cannot reach the side of a polygon whose frame is `frame` and whose
// receiving normal is `normal`: the side faces away, lies beyond the range or outside the cone.
// Conservative: true may still mean no light arrives. The direct pass culls per surface with it
// and the plan drops luminaires it rules out for every surface.
bool lightCanReachSide(const PunctualLight& light, const Frame& frame, const Vec3& normal);

// A photometric light at a node: position and frame from the node's world transform (nadir −Z,
// C0 +X), intensity = colour × multiplier × the TILT factor at the node's tilt (the angle
// between its nadir and world down, −Y). Throws InputError (naming `element`) when the
// transform collapses the frame.
PunctualLight photometricLight(std::string name, int node, const Mat4& world,
                               std::shared_ptr<const photometry::PhotometricDistribution> distribution,
                               const Rgb& colour, double multiplier, std::string source,
                               const std::string& element);

// Gives every node named `node` the file's distribution: its punctual light (if it has one)
// becomes a photometric light of that colour, otherwise one is added. Throws InputError when
// no node has the name or the file is bad.
void attachLightFiles(Scene& scene, const std::vector<LightFile>& files);

// The CIE overcast sky whose unobstructed horizontal illuminance is `lux`: L_z = 9 E_h / (7π).
OvercastSky overcastSky(double lux);

}  // namespace rad
