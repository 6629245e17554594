#pragma once
// Which surfaces a ray's hit stands for, and how many elements a solution holds.
#include "engine/mesh/solution.h"
#include "engine/scene/polygon.h"
#include "engine/visibility/visibility.h"

#include <cstdint>
#include <vector>

namespace rad {

// The surfaces a ray's hit stands for: the side of the polygon it met, and the polygons lying
// over that place when the polygon is partly hidden under coplanar ones (repeats possible).
void appendSurfacesAt(const Solution& solution, const std::vector<Polygon>& polygons, const RayHit& hit,
                      std::vector<uint32_t>& out);

size_t elementCount(const Solution& solution);

}  // namespace rad
