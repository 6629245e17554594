#pragma once
// Polygon clipping used to restrict emitters to the part of an element inside its polygon.
#include "engine/core/types.h"

#include <vector>

namespace rad {

using Polygon2 = std::vector<Vec2>;

// Clips a convex polygon to the rectangle [s0, s1] × [t0, t1] (Sutherland–Hodgman).
Polygon2 clipToRect(const Polygon2& poly, double s0, double t0, double s1, double t1);
double signedArea(const Polygon2& poly);
Vec2 centroid(const Polygon2& poly);

// Clips a planar polygon to the half-space n · (y − x) >= 0.
std::vector<Vec3> clipToHalfSpace(const std::vector<Vec3>& poly, const Vec3& x, const Vec3& n);

}  // namespace rad
