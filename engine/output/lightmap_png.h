#pragma once
// The 8-bit copy of a lightmap page: RGBM in a PNG (RGBA, 8 bits, no sRGB curve), for engines
// that cannot sample float textures. Linear lux = (r, g, b) × a × range, each of r, g, b, a
// read as byte / 255 without sRGB decoding; `range` is chosen per page and named in scene.glb.
#include "engine/output/exr_pages.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rad {

// "lightmaps/page_007.rgbm.png": beside the page's EXR, relative to the bake directory.
std::string lightmapRgbmUri(int page, const std::string& group = "");

// The page's largest channel rounded up to a whole lux (at least 1): every texel encodes
// without clipping, and the value reads exactly in JSON.
double rgbmRange(const LightmapImage& image);

// RGBA bytes, row-major from the top row. M (alpha) is the smallest step of range / 255 that
// holds the texel's largest channel, so no channel clips; black stays exactly black.
std::vector<uint8_t> encodeRgbm(const LightmapImage& image, double range);
LightmapImage decodeRgbm(const std::vector<uint8_t>& rgba, int width, int height, double range);

// The most a decoded channel can differ from the float it encodes, for a texel whose largest
// channel is `max_channel`: half a byte step of M × range, where M × range < max_channel +
// range / 255, so 0.5 / 255 × (max_channel + range / 255).
double rgbmErrorBound(double max_channel, double range);

// Encodes and writes the PNG; returns the range used. Throws std::runtime_error naming the file.
double writeRgbmPng(const std::filesystem::path& path, const LightmapImage& image);
// Reads and decodes an RGBM PNG (tests and tools). Throws std::runtime_error naming the file.
LightmapImage readRgbmPng(const std::filesystem::path& path, double range);

}  // namespace rad
