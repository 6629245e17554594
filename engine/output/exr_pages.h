#pragma once
// Lightmap pages: texels of irradiance (lux, linear Rec.709) rendered from a Solution onto
// the atlas, dilated into each chart's padding ring, and written as 32-bit float OpenEXR
// (half floats overflow at 65504, direct sunlight reaches 1e5 lux).
#include "engine/core/types.h"
#include "engine/output/atlas.h"
#include "engine/output/texel_irradiance.h"
#include "engine/scene/polygon.h"
#include "engine/mesh/solution.h"

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace rad {

struct LightmapImage {
  int width = 0;
  int height = 0;
  std::vector<float> rgb;  // row-major from the top row, 3 floats per texel

  LightmapImage() = default;
  LightmapImage(int w, int h) : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3, 0.0f) {}
  size_t index(int x, int y) const { return (static_cast<size_t>(y) * width + x) * 3; }
  Rgb at(int x, int y) const {
    const size_t i = index(x, y);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
  void set(int x, int y, const Rgb& c);  // stores a finite, non-negative float triple
};

// "lightmaps/page_007.exr": the page's path relative to the bake directory (and to scene.glb);
// a light group's pages are in its folder, "lightmaps/<group>/page_007.exr".
std::string lightmapFolder(const std::string& group = "");
std::string lightmapPageUri(int page, const std::string& group = "");

// Texel value = `source` at the texel's site (texel_irradiance.h: its centre when that lies in
// the polygon, else the polygon's nearest point in the texel) for every texel meeting the
// polygon (texels of the frame rectangle outside it take their nearest such texel), then
// dilation: each chart's padding ring copies the nearest chart texel outward, and free page
// texels within a few texels of a chart copy the nearest filled texel.
LightmapImage renderLightmapPage(const std::vector<Polygon>& polygons, const Solution& solution,
                                 const Atlas& atlas, int page, const TexelIrradiance& source);
// Every page, all in memory (tests; the bake writes them one at a time).
std::vector<LightmapImage> renderLightmapPages(const std::vector<Polygon>& polygons, const Solution& solution,
                                               const Atlas& atlas, const TexelIrradiance& source);
// The same with the element method (ElementTexels): the element functions at the texels.
LightmapImage renderLightmapPage(const std::vector<Polygon>& polygons, const Solution& solution,
                                 const Atlas& atlas, int page);
std::vector<LightmapImage> renderLightmapPages(const std::vector<Polygon>& polygons,
                                               const Solution& solution, const Atlas& atlas);

// The files of one written page, relative to the bake directory (and to scene.glb).
struct LightmapPageFiles {
  std::string hdr;        // the float EXR
  std::string encoded;    // its RGBM PNG (engine/output/lightmap_png.h)
  double range = 1.0;     // the PNG's RGBM range: lux = rgb × a × range
  int width = 0, height = 0;
  std::string checker;    // the density checker PNG, when written (engine/output/lightmap_checker.h)
  std::string direction_hdr, direction;  // the directional page's EXR and PNG, when written (direction_pages.h)
};

// Renders and writes every page under out_dir (the EXR and its RGBM PNG), holding one page at a
// time; a light group's into its folder (lightmapFolder).
std::vector<LightmapPageFiles> writeLightmapPages(const std::vector<Polygon>& polygons, const Solution& solution,
                                                  const Atlas& atlas, const std::filesystem::path& out_dir,
                                                  const TexelIrradiance& source, const std::string& group = "");

// A light group's pages, on the bake's atlas.
struct LightmapGroupPages {
  std::string name;
  std::vector<LightmapPageFiles> pages;
};

// A light group's texels: its solution on the bake's mesh, and its texel method over it.
struct GroupTexelSource {
  std::string name;
  std::string folder;  // under lightmaps/
  const Solution* solution = nullptr;
  const TexelIrradiance* texels = nullptr;
};

// Each group's pages into its folder and the bake's pages as their sum, texel by texel, so that
// a mix with every weight 1 is the bake's page (the gathered texels' reconstruction clamps each
// group's reflected light at zero, which a sum of the all-on answer would not). Two pages in
// memory at a time.
struct GroupedPages {
  std::vector<LightmapPageFiles> sum;
  std::vector<LightmapGroupPages> groups;
};
GroupedPages writeGroupedLightmapPages(const std::vector<Polygon>& polygons, const Atlas& atlas,
                                       const std::filesystem::path& out_dir,
                                       const std::vector<GroupTexelSource>& groups);
// The same with the element method (ElementTexels).
std::vector<LightmapPageFiles> writeLightmapPages(const std::vector<Polygon>& polygons,
                                            const Solution& solution, const Atlas& atlas,
                                            const std::filesystem::path& out_dir);

// FLOAT channels R, G, B. Throws std::runtime_error naming the file on failure.
void writeExr(const std::filesystem::path& path, const LightmapImage& image);
LightmapImage readExr(const std::filesystem::path& path);
// Channel name → pixel type ("float", "half", "uint") of an EXR file's header.
std::map<std::string, std::string> exrChannelTypes(const std::filesystem::path& path);

}  // namespace rad
