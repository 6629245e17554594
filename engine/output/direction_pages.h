#pragma once
// Directional lightmaps: beside each irradiance page, lightmaps/direction_NNN.exr (float) and
// lightmaps/direction_NNN.png (8-bit RGB, no sRGB curve), on the same atlas, whose texels hold
// 0.5 + 0.5 D: D the light's dominant direction in world space (glTF axes), its length the
// light's directionality (GatheredTexels::directions). Dilated as the irradiance pages are.
#include "engine/output/atlas.h"
#include "engine/output/exr_pages.h"
#include "engine/output/texel_irradiance.h"
#include "engine/scene/polygon.h"
#include "engine/mesh/solution.h"

#include <filesystem>
#include <string>
#include <vector>

namespace rad {

// "lightmaps/direction_007.exr" and "lightmaps/direction_007.png", relative to the bake directory.
std::string lightmapDirectionUri(int page, const char* extension);

// Renders and writes every page's direction files and records their uris in `pages` (one entry
// per atlas page). Throws std::runtime_error naming the file on failure.
void writeDirectionPages(const std::vector<Polygon>& polygons, const Solution& solution, const Atlas& atlas,
                         const std::filesystem::path& out_dir, const DirectionTexels& directions,
                         std::vector<LightmapPageFiles>& pages);

}  // namespace rad
