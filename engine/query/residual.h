#pragma once
// The residual of a solution, estimated from the point query.
#include "engine/mesh/solution.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/visibility/visibility.h"

#include <vector>

namespace rad {

// ‖B − E − KB‖ / ‖B‖ estimated on a deterministic sample of leaves.
double estimateResidual(const Scene& scene, const std::vector<Polygon>& polygons,
                        const Solution& solution, const Visibility& vis, size_t samples = 64);


}  // namespace rad
