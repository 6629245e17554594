#include "engine/mesh/surfaces_at.h"

namespace rad {

void appendSurfacesAt(const Solution& solution, const std::vector<Polygon>& polygons, const RayHit& hit,
                      std::vector<uint32_t>& out) {
  const int side = hit.back ? 1 : 0;
  if (const int32_t s = solution.surface_of[hit.polygon][side]; s >= 0) out.push_back(static_cast<uint32_t>(s));
  // The ray may have met the hidden part of a polygon that smaller ones lie over, in the same
  // place: they are the surface there.
  for (const uint32_t over : polygons[hit.polygon].hidden_by)
    if (const int32_t s = solution.surface_of[over][side]; s >= 0) out.push_back(static_cast<uint32_t>(s));
}

size_t elementCount(const Solution& solution) {
  size_t n = 0;
  for (const auto& h : solution.hierarchies) n += h.elements.size();
  return n;
}

}  // namespace rad
