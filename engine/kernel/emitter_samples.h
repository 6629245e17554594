#pragma once
// The points that stand for an emitter element in shadow rays, and the share of them a
// receiver point sees. The solver's transfers and the point gather use the same ones.
#include "engine/mesh/hierarchy.h"
#include "engine/visibility/visibility.h"

#include <span>
#include <vector>

namespace rad {

// The rectangle's 2×2 Gauss points that lie in its pieces, else (a sliver between them) the
// centroids of its (up to four) largest pieces; lifted off the surface by eps along its normal.
std::vector<Vec3> emitterSamples(const Frame& f, const FrameRect& r, const Pieces& pieces,
                                 const Vec3& normal, double eps);

// An n × n grid of cell centres of the rectangle, those in its pieces (as emitterSamples): a
// denser view of an emitter that is partly hidden, where four samples give the visible share
// only in quarters.
constexpr int kPenumbraSamplesPerAxis = 5;
std::vector<Vec3> penumbraSamples(const Frame& f, const FrameRect& r, const Pieces& pieces,
                                  const Vec3& normal, double eps, int n);

// The rectangle's corners, edge midpoints and centre (corners and edges inset by kBorderInset
// of its size), those in its pieces (as emitterSamples): where a shadow boundary runs along an
// edge it shares with a partly hidden neighbour, these see it when the Gauss points do not.
constexpr double kBorderInset = 0.005;
std::vector<Vec3> borderSamples(const Frame& f, const FrameRect& r, const Pieces& pieces, const Vec3& normal,
                                double eps);

// Share of `samples` above the horizon of (from, n) that `from` sees. With none above the
// horizon the closed-form factor is all there is to go by, so it counts as visible.
double visibleFraction(const Visibility& vis, const Vec3& from, const Vec3& n,
                       const std::vector<Vec3>& samples);

// As visibleFraction, each sample weighted by the point-to-point kernel cos cos / r² toward it:
// over a large emitter the visible part's share of the light, not of the area.
// With `brightness` (one per sample: the emitter's radiosity there over its mean), each visible
// sample counts that much: the share of the light a uniform emitter would send that arrives,
// which exceeds 1 where the visible part is the brighter and is 0 where only dark parts are seen.
double kernelWeightedVisibleFraction(const Visibility& vis, const Vec3& from, const Vec3& n,
                                     const std::vector<Vec3>& samples, const Vec3& emitter_normal,
                                     std::span<const double> brightness = {});

}  // namespace rad
