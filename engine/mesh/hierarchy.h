#pragma once
// Operations on one surface's element hierarchy, in any of the bases of basis.h.
#include "engine/kernel/clip.h"
#include "engine/scene/polygon.h"
#include "engine/mesh/basis.h"
#include "engine/mesh/solution.h"
#include "storage/element_store.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include <vector>

namespace rad {

// The part of an element's rectangle inside its polygon, as convex pieces in frame
// coordinates. A fully covered element is the single rectangle.
using Pieces = std::vector<Polygon2>;

Pieces polygonPieces(const Polygon& polygon);
Pieces clipPieces(const Pieces& pieces, double s0, double t0, double s1, double t1);
double piecesArea(const Pieces& pieces);
// Whether the pieces are the whole rectangle (clipPieces gives a covered rectangle as itself).
bool coversRect(const Pieces& pieces, const FrameRect& r);
// Whether the frame point (s, t) lies in one of the (convex) pieces, edges included.
bool insidePieces(const Pieces& pieces, const Vec2& st);
std::vector<Vec3> toWorld(const Frame& frame, const Polygon2& piece);

// The element's edge lengths in metres along u and v.
inline double elementWidth(const Frame& f, const Element& e) { return (e.s1 - e.s0) * glm::length(f.u); }
inline double elementHeight(const Frame& f, const Element& e) { return (e.t1 - e.t0) * glm::length(f.v); }
inline double elementArea(const Frame& f, const Element& e) {
  return (e.s1 - e.s0) * (e.t1 - e.t0) * f.area();
}

// Where an element's children go: four quadrants, or, when the element is more than
// `strip_aspect` times longer than wide (in metres), four strips cut across its length (the
// seed's non-standard decomposition, 5.1). strip_aspect 0 or infinite: always quadrants.
std::vector<FrameRect> childRects(const FrameRect& r, const Frame& frame, double strip_aspect);
inline FrameRect rectOf(const Element& e) { return {e.s0, e.t0, e.s1, e.t1}; }

// (1/|rect|)·∫ over the pieces of each basis function of the rectangle.
BasisValues coveredMoments(BasisKind kind, const FrameRect& rect, const Pieces& pieces);

// The root element of a polygon's hierarchy in the given basis, with all values zero.
SurfaceHierarchy makeHierarchy(const Polygon& polygon, BasisKind basis = BasisKind::haar);

// Splits a leaf by childRects; the children inherit the leaf's function (pushed onto their
// bases), so the represented function is unchanged. `pieces` are the leaf's pieces; returns
// the children's, in child order.
std::vector<Pieces> splitElement(SurfaceHierarchy& h, int32_t index, const Frame& frame,
                                 const Pieces& pieces, double strip_aspect);
// The pieces of each child of an inner element.
std::vector<Pieces> childPieces(const SurfaceHierarchy& h, int32_t index, const Pieces& pieces);

// Adds the irradiance gathered at each level to the leaves below it (and ρ× it to their
// radiosity and unshot radiosity), then recomputes every inner node from its children: for
// Haar the average weighted by the area inside the polygon, for M2/M3 the L2 projection of
// the children's polynomials over the rectangle (the function extended over the frame).
// `unshot_reflectance` in place of ρ for the unshot radiosity: 0 where what is gathered is light
// already accounted for (the geometric tail's last sweep, solver/geometric_tail.h).
void pushPull(SurfaceHierarchy& h, const Rgb& reflectance, const Rgb& unshot_reflectance);
inline void pushPull(SurfaceHierarchy& h, const Rgb& reflectance) { pushPull(h, reflectance, reflectance); }

// A field's flux (lm, RGB) over the whole surface: on the real polygon only.
Rgb fieldFlux(const SurfaceHierarchy& h, const Frame& frame, Field f);
inline Rgb unshotFlux(const SurfaceHierarchy& h, const Frame& frame) { return fieldFlux(h, frame, Field::unshot); }
// Adds `share` (per channel) of the irradiance the surface has, everywhere, and ρ times that to
// its radiosity (not to its unshot radiosity). The projections are linear, so every level and
// coefficient is scaled alike.
void addIrradianceShare(SurfaceHierarchy& h, const Rgb& share, const Rgb& reflectance);// For every element, the unshot flux (lm, RGB) on the polygon of the leaves below it: what a
// shooter node built on it must emit.
std::vector<Rgb> subtreeUnshotFlux(const SurfaceHierarchy& h, const Frame& frame);
// Flux (lm, luminance) gathered during the current shot, over every level, on the polygon.
double gatheredFlux(const SurfaceHierarchy& h, const Frame& frame);
void clearUnshot(SurfaceHierarchy& h);
void scaleGathered(SurfaceHierarchy& h, const Rgb& scale);
inline void scaleGathered(SurfaceHierarchy& h, double scale) { scaleGathered(h, Rgb(scale)); }
// Every element back to the emission alone: radiosity and unshot the (constant) exitance.
void resetToEmission(SurfaceHierarchy& h, const Rgb& exitance);

// The element store's record of a hierarchy: a header naming the basis, then the elements and
// the side arrays.
struct HierarchyRecordHeader {
  std::array<char, 4> magic;
  uint32_t basis;
  uint64_t elements;
  uint64_t higher;
  uint64_t moments;
};
std::vector<std::byte> hierarchyRecord(const SurfaceHierarchy& h);
// The same record as pieces over the hierarchy's own arrays (the header here), not joined:
// what putHierarchy gives the store. Valid while `h` is unchanged.
class HierarchyRecordPieces {
 public:
  explicit HierarchyRecordPieces(const SurfaceHierarchy& h);
  HierarchyRecordPieces(const HierarchyRecordPieces&) = delete;
  HierarchyRecordPieces& operator=(const HierarchyRecordPieces&) = delete;
  storage::RecordPieces pieces() const { return pieces_; }

 private:
  HierarchyRecordHeader header_;
  std::array<std::span<const std::byte>, 4> pieces_;
};
// Puts `h` as the record `key` without joining it into one buffer (a paged solve's largest
// hierarchies are megabytes): SqliteStore writes it from the arrays a part at a time.
void putHierarchy(storage::ElementStore& store, storage::RecordKey key, const SurfaceHierarchy& h);
// Reads the record `key` straight into a hierarchy's arrays (SqliteStore: a part at a time);
// nullopt when there is none; throws as readHierarchyRecord does.
std::optional<SurfaceHierarchy> getHierarchy(const storage::ElementStore& store, storage::RecordKey key,
                                             BasisKind expected, const std::string& what);
// Reads a record back; `expected` is the basis the surface is solved in. Throws
// std::runtime_error naming `what` when the record is malformed or of another basis. A bare
// element array (the record of builds before the bases) reads as Haar.
SurfaceHierarchy readHierarchyRecord(std::span<const std::byte> bytes, BasisKind expected,
                                     const std::string& what);

}  // namespace rad
