#include "engine/output/lightmap_checker.h"

#include <stb_image_write.h>

#include <array>
#include <cstdio>
#include <stdexcept>

namespace rad {
namespace {

// Six saturated hues: neighbouring charts (consecutive surfaces) differ, so chart edges show.
constexpr std::array<std::array<uint8_t, 3>, 6> kHues{{{230, 80, 80}, {80, 200, 80}, {90, 120, 240},
                                                       {230, 200, 60}, {200, 90, 220}, {70, 200, 210}}};

std::array<uint8_t, 3> checkerTexel(const Chart& chart, int i, int j) {
  const auto& hue = kHues[chart.surface % kHues.size()];
  if ((i + j) % 2 == 0) return hue;
  return {uint8_t(hue[0] / 3), uint8_t(hue[1] / 3), uint8_t(hue[2] / 3)};
}

}  // namespace

std::string lightmapCheckerUri(int page) {
  char name[32];
  std::snprintf(name, sizeof(name), "checker_%03d.png", page);
  return std::string("lightmaps/") + name;
}

std::vector<uint8_t> checkerPage(const Atlas& atlas, int page) {
  const int size = atlas.pageSize();
  std::vector<uint8_t> rgb(static_cast<size_t>(size) * size * 3, 0);
  for (const Chart& chart : atlas.charts()) {
    if (chart.page != page) continue;
    for (int j = 0; j < chart.height; ++j)
      for (int i = 0; i < chart.width; ++i) {
        const auto texel = checkerTexel(chart, i, j);
        const size_t at = (static_cast<size_t>(chart.y + j) * size + chart.x + i) * 3;
        for (int k = 0; k < 3; ++k) rgb[at + k] = texel[k];
      }
  }
  return rgb;
}

void writeCheckerPages(const Atlas& atlas, const std::filesystem::path& out_dir,
                       std::vector<LightmapPageFiles>& pages) {
  std::filesystem::create_directories(out_dir / "lightmaps");
  const int size = atlas.pageSize();
  for (int p = 0; p < atlas.pageCount() && p < static_cast<int>(pages.size()); ++p) {
    const std::string uri = lightmapCheckerUri(p);
    const std::filesystem::path path = out_dir / uri;
    const std::vector<uint8_t> rgb = checkerPage(atlas, p);
    if (!stbi_write_png(path.c_str(), size, size, 3, rgb.data(), size * 3))
      throw std::runtime_error(path.string() + ": cannot write the checker PNG");
    pages[p].checker = uri;
  }
}

}  // namespace rad
