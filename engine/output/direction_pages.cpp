#include "engine/output/direction_pages.h"

#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>

namespace rad {

std::string lightmapDirectionUri(int page, const char* extension) {
  char name[64];
  std::snprintf(name, sizeof(name), "direction_%03d.%s", page, extension);
  return lightmapFolder() + name;
}

namespace {

void writeDirectionPng(const std::filesystem::path& path, const LightmapImage& image) {
  std::vector<uint8_t> bytes(image.rgb.size());
  for (size_t i = 0; i < bytes.size(); ++i)
    bytes[i] = uint8_t(std::lround(255.0 * std::clamp(double(image.rgb[i]), 0.0, 1.0)));
  if (!stbi_write_png(path.c_str(), image.width, image.height, 3, bytes.data(), image.width * 3))
    throw std::runtime_error(path.string() + ": cannot write the directional lightmap PNG");
}

}  // namespace

void writeDirectionPages(const std::vector<Polygon>& polygons, const Solution& solution, const Atlas& atlas,
                         const std::filesystem::path& out_dir, const DirectionTexels& directions,
                         std::vector<LightmapPageFiles>& pages) {
  for (int p = 0; p < atlas.pageCount(); ++p) {
    const LightmapImage image = renderLightmapPage(polygons, solution, atlas, p, directions);
    LightmapPageFiles& files = pages.at(size_t(p));
    files.direction_hdr = lightmapDirectionUri(p, "exr");
    files.direction = lightmapDirectionUri(p, "png");
    writeExr(out_dir / files.direction_hdr, image);
    writeDirectionPng(out_dir / files.direction, image);
  }
}

}  // namespace rad
