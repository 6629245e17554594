#pragma once
// The density checker: lightmaps/checker_NNN.png, one per page, where every chart's texels
// alternate light and dark (texel (i, j) light when i + j is even) in a colour of the chart's
// own, and the padding and free texels are black. Shown as a lightMap (or base colour) through
// TEXCOORD_1 it makes the texel size visible on every surface.
#include "engine/output/atlas.h"
#include "engine/output/exr_pages.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rad {

// "lightmaps/checker_007.png", relative to the bake directory.
std::string lightmapCheckerUri(int page);

// RGB bytes of page `page`, row-major from the top row.
std::vector<uint8_t> checkerPage(const Atlas& atlas, int page);

// Writes every page's checker and records its uri in `pages` (one entry per atlas page).
// Throws std::runtime_error naming the file on failure.
void writeCheckerPages(const Atlas& atlas, const std::filesystem::path& out_dir,
                       std::vector<LightmapPageFiles>& pages);

}  // namespace rad
