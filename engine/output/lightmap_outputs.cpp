#include "engine/output/lightmap_outputs.h"

#include "engine/output/direction_pages.h"
#include "engine/output/lightmap_checker.h"

namespace rad {

LightmapOutputs writeLightmapOutputs(const Scene& scene, const std::vector<Polygon>& polygons,
                                     const Solution& solution, const BakeOptions& options,
                                     const TexelIrradiance& texels, const std::filesystem::path& out_dir,
                                     const std::vector<GroupTexelSource>& groups,
                                     const DirectionTexels* directions) {
  LightmapOutputs out;
  const std::vector<double> region_density = regionTexelDensities(scene.regions);
  out.atlas = Atlas::build(polygons, solution, options, region_density);
  out.density = densityByRegion(out.atlas, polygons, solution, scene.regions, options);
  out.warnings = densityWarnings(out.density, options.lightmap_page_size);
  if (groups.empty()) {
    out.pages = writeLightmapPages(polygons, solution, out.atlas, out_dir, texels);
  } else {
    GroupedPages grouped = writeGroupedLightmapPages(polygons, out.atlas, out_dir, groups);
    out.pages = std::move(grouped.sum);
    out.groups = std::move(grouped.groups);
  }
  if (options.lightmap_checker) writeCheckerPages(out.atlas, out_dir, out.pages);
  if (directions) writeDirectionPages(polygons, solution, out.atlas, out_dir, *directions, out.pages);
  out.glb = writeLightmappedGlb(scene, polygons, solution, out.atlas, out.pages, out.density, out_dir / "scene.glb",
                                out.groups);
  return out;
}

}  // namespace rad
