#pragma once
// Lightmap texel density (texels per metre) by region: what the bake and each glTF region
// (node extras.radiosity.texel_density) asked for, and what their charts got. One row per
// region with lightmapped surfaces, so report.json and scene.glb stay small at any chart count.
#include "engine/options.h"
#include "engine/output/atlas.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/mesh/solution.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rad {

struct RegionDensity {
  uint32_t region = 0;
  std::string node;                 // the node that set the region ("" for the default region)
  std::optional<double> requested;  // asked for; none: the bake's, chosen from target_texels
  double texels_per_m = 0.0;        // what its charts were sized for before any fit to a page
  size_t charts = 0;
  size_t texels = 0;
  size_t shrunk_charts = 0;         // charts below `requested` along an axis, to fit a page
  double min_texels_per_m = 0.0;    // over the region's charts and both axes (the 1-texel
  double max_texels_per_m = 0.0;    // floor and whole-texel rounding make small charts denser)
};

// Throws InputError when both texel_size and texel_density are set (one is the other's inverse).
void checkTexelDensityOptions(const BakeOptions& options);

// Each region's own density, by region index (0: it has none), for Atlas::build.
std::vector<double> regionTexelDensities(const std::vector<Region>& regions);

std::vector<RegionDensity> densityByRegion(const Atlas& atlas, const std::vector<Polygon>& polygons,
                                           const Solution& solution, const std::vector<Region>& regions,
                                           const BakeOptions& options);

// {"unit": "texels_per_metre", "min": .., "max": .., "regions": [{"region", "node", ...}]}:
// report.json's lightmaps.texel_density and scene.glb's RADIOSITY_lightmap.texel_density
// ("node" absent for the default region, "requested" absent where target_texels chose).
nlohmann::json densityJson(const std::vector<RegionDensity>& rows);

// One warning per region whose charts were shrunk (or whose density the bake lowered) to fit a page.
std::vector<std::string> densityWarnings(const std::vector<RegionDensity>& rows, int page_size);

}  // namespace rad
