#pragma once
// Operations on one surface's Haar element hierarchy.
#include "engine/kernel/clip.h"
#include "engine/scene/polygon.h"
#include "engine/solver/solution.h"

#include <vector>

namespace rad {

// The part of an element's rectangle inside its polygon, as convex pieces in frame
// coordinates. A fully covered element is the single rectangle.
using Pieces = std::vector<Polygon2>;

Pieces polygonPieces(const Polygon& polygon);
Pieces clipPieces(const Pieces& pieces, double s0, double t0, double s1, double t1);
double piecesArea(const Pieces& pieces);
std::vector<Vec3> toWorld(const Frame& frame, const Polygon2& piece);

// The element's edge lengths in metres along u and v.
inline double elementWidth(const Frame& f, const Element& e) { return (e.s1 - e.s0) * glm::length(f.u); }
inline double elementHeight(const Frame& f, const Element& e) { return (e.t1 - e.t0) * glm::length(f.v); }
inline double elementArea(const Frame& f, const Element& e) {
  return (e.s1 - e.s0) * (e.t1 - e.t0) * f.area();
}

struct FrameRect {
  double s0, t0, s1, t1;
};
// Where an element's children go: four quadrants, or two strips across a thin element
// (the non-standard decomposition), decided by the element's shape in metres.
std::vector<FrameRect> childRects(const FrameRect& r, const Frame& frame);
inline FrameRect rectOf(const Element& e) { return {e.s0, e.t0, e.s1, e.t1}; }

// The root element of a polygon's hierarchy, with all values zero.
SurfaceHierarchy makeHierarchy(const Polygon& polygon);

// Splits a leaf into four (or two across a thin element: the non-standard decomposition);
// the children inherit the leaf's values, so the represented function is unchanged.
// `pieces` are the leaf's pieces; returns the children's, in child order.
std::vector<Pieces> splitElement(SurfaceHierarchy& h, int32_t index, const Frame& frame,
                                 const Pieces& pieces);
// The pieces of each child of an inner element.
std::vector<Pieces> childPieces(const SurfaceHierarchy& h, int32_t index, const Pieces& pieces);

// Adds the irradiance gathered at each level to the leaves below it (and ρ× it to their
// radiosity and unshot radiosity), then recomputes every inner node as the average of its
// children weighted by the area inside the polygon.
void pushPull(SurfaceHierarchy& h, const Rgb& reflectance);

// Unshot flux (lm, RGB) of the whole surface.
Rgb unshotFlux(const SurfaceHierarchy& h, const Frame& frame);
void clearUnshot(SurfaceHierarchy& h);

}  // namespace rad
