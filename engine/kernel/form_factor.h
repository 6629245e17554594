#pragma once
// Form factors. The Galerkin kernel of the solver integrates over the receiver element by
// Gauss–Legendre quadrature and, at each receiver point, over the emitter element in closed
// form (Lambert's contour formula, as Baum et al. 1989 recommend). The closed form keeps the
// near-singular cases (room corners, touching elements) finite and bounded: at any point the
// unoccluded form factors of the surfaces around it sum to at most 1.
#include "engine/core/types.h"

#include <vector>

namespace rad {

// atan2(y, x) for y >= 0: the angle in [0, π] between two vectors, from the length of their cross
// product and their dot product. Within 2 ulp of std::atan2; the contour integral calls it per
// edge per quadrature point, and glibc's atan2 took a quarter of a bake's time (its special
// cases and correctly rounded slow path are what the kernel does not need).
double angleFromSinCos(double y, double x);

// Form factor from the differential area at x (normal n) to the planar polygon `poly`
// (world space, any winding), restricted to the part above x's tangent plane. The polygon
// emits from the side its normal `emitter_normal` points to; x behind it gets 0.
double pointPolygonFormFactor(const Vec3& x, const Vec3& n, const std::vector<Vec3>& poly,
                              const Vec3& emitter_normal);

}  // namespace rad
