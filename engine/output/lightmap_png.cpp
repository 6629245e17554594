#include "engine/output/lightmap_png.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

namespace rad {
namespace {

uint8_t toByte(double unit) { return static_cast<uint8_t>(std::clamp(std::lround(unit * 255.0), 0L, 255L)); }

}  // namespace

std::string lightmapRgbmUri(int page, const std::string& group) {
  char name[40];
  std::snprintf(name, sizeof(name), "page_%03d.rgbm.png", page);
  return lightmapFolder(group) + name;
}

double rgbmRange(const LightmapImage& image) {
  const float largest = image.rgb.empty() ? 0.0f : *std::max_element(image.rgb.begin(), image.rgb.end());
  return std::max(1.0, std::ceil(static_cast<double>(largest)));
}

std::vector<uint8_t> encodeRgbm(const LightmapImage& image, double range) {
  std::vector<uint8_t> rgba(static_cast<size_t>(image.width) * image.height * 4, 0);
  for (size_t t = 0; t * 3 < image.rgb.size(); ++t) {
    const float* c = &image.rgb[t * 3];
    const double largest = std::max({c[0], c[1], c[2]});
    if (!(largest > 0.0)) continue;  // black (and the clean zeroes of LightmapImage::set)
    // Rounding M up keeps every channel at or below 1 after dividing by M × range.
    const double m = std::clamp(std::ceil(largest / range * 255.0 - 1e-9), 1.0, 255.0) / 255.0;
    const double scale = m * range;
    for (int k = 0; k < 3; ++k) rgba[t * 4 + k] = toByte(c[k] / scale);
    rgba[t * 4 + 3] = toByte(m);
  }
  return rgba;
}

LightmapImage decodeRgbm(const std::vector<uint8_t>& rgba, int width, int height, double range) {
  LightmapImage image(width, height);
  for (size_t t = 0; t < static_cast<size_t>(width) * height; ++t) {
    const double scale = rgba[t * 4 + 3] / 255.0 * range;
    for (int k = 0; k < 3; ++k) image.rgb[t * 3 + k] = static_cast<float>(rgba[t * 4 + k] / 255.0 * scale);
  }
  return image;
}

double rgbmErrorBound(double max_channel, double range) { return 0.5 / 255.0 * (max_channel + range / 255.0); }

double writeRgbmPng(const std::filesystem::path& path, const LightmapImage& image) {
  const double range = rgbmRange(image);
  const std::vector<uint8_t> rgba = encodeRgbm(image, range);
  if (image.width <= 0 || image.height <= 0 ||
      !stbi_write_png(path.c_str(), image.width, image.height, 4, rgba.data(), image.width * 4))
    throw std::runtime_error(path.string() + ": cannot write the RGBM PNG");
  return range;
}

LightmapImage readRgbmPng(const std::filesystem::path& path, double range) {
  int width = 0, height = 0, channels = 0;
  const std::unique_ptr<stbi_uc, void (*)(void*)> pixels(stbi_load(path.c_str(), &width, &height, &channels, 4),
                                                         stbi_image_free);
  if (!pixels) throw std::runtime_error(path.string() + ": cannot read the PNG: " + stbi_failure_reason());
  if (channels != 4) throw std::runtime_error(path.string() + ": an RGBM PNG has 4 channels, this one " + std::to_string(channels));
  const std::vector<uint8_t> rgba(pixels.get(), pixels.get() + static_cast<size_t>(width) * height * 4);
  return decodeRgbm(rgba, width, height, range);
}

}  // namespace rad
