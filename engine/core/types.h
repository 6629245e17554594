#pragma once
// Basic value types shared by every engine stage. Double precision throughout the
// engine: form factors of millimetre slivers in kilometre scenes lose everything in float.
#include <glm/glm.hpp>

#include <stdexcept>
#include <string>

namespace rad {

using Vec2 = glm::dvec2;
using Vec3 = glm::dvec3;
using Mat4 = glm::dmat4;

// Linear Rec.709 RGB. Photometric quantities carry their value in the luminance (Y) of
// the triple: a white (1,1,1) light of 1000 cd has Y = 1000.
using Rgb = glm::dvec3;

inline double luminance(const Rgb& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

inline bool isFinite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Bad input: the message is one line that names the file, the element and the problem.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rad
