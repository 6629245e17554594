#pragma once
// A bake's lightmap outputs in order: the atlas (the bake's texel density and each region's),
// the pages (EXR and RGBM PNG), the optional density checker, and scene.glb referencing them.
#include "engine/options.h"
#include "engine/output/atlas.h"
#include "engine/output/exr_pages.h"
#include "engine/output/gltf_export.h"
#include "engine/output/texel_density.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/mesh/solution.h"

#include <filesystem>
#include <string>
#include <vector>

namespace rad {

struct LightmapOutputs {
  Atlas atlas;
  std::vector<LightmapPageFiles> pages;
  std::vector<LightmapGroupPages> groups;  // each light group's pages, on the same atlas
  std::vector<RegionDensity> density;
  GlbExportStats glb;
  std::vector<std::string> warnings;  // charts shrunk below their density to fit a page
};

// `options.lightmap_page_size` is the page side the bake may use (the memory plan's, if any).
// With light groups, the pages are the groups' sum (writeGroupedLightmapPages) and `texels` is
// not read for them. With `directions` every page also gets its directional page (the all-on
// light's, with light groups too).
LightmapOutputs writeLightmapOutputs(const Scene& scene, const std::vector<Polygon>& polygons,
                                     const Solution& solution, const BakeOptions& options,
                                     const TexelIrradiance& texels, const std::filesystem::path& out_dir,
                                     const std::vector<GroupTexelSource>& groups = {},
                                     const DirectionTexels* directions = nullptr);

}  // namespace rad
