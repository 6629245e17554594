#include "engine/output/raster.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace rad {
namespace {

struct Glyph {
  char c;
  std::array<const char*, kGlyphHeight> rows;
};

// What the lux labels and legend titles use: digits, a few signs and lower-case letters.
constexpr Glyph kFont[] = {
    {'0', {" ### ", "#   #", "#  ##", "# # #", "##  #", "#   #", " ### "}},
    {'1', {"  #  ", " ##  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "}},
    {'2', {" ### ", "#   #", "    #", "   # ", "  #  ", " #   ", "#####"}},
    {'3', {"#####", "   # ", "  #  ", "   # ", "    #", "#   #", " ### "}},
    {'4', {"   # ", "  ## ", " # # ", "#  # ", "#####", "   # ", "   # "}},
    {'5', {"#####", "#    ", "#### ", "    #", "    #", "#   #", " ### "}},
    {'6', {"  ## ", " #   ", "#    ", "#### ", "#   #", "#   #", " ### "}},
    {'7', {"#####", "    #", "   # ", "  #  ", " #   ", " #   ", " #   "}},
    {'8', {" ### ", "#   #", "#   #", " ### ", "#   #", "#   #", " ### "}},
    {'9', {" ### ", "#   #", "#   #", " ####", "    #", "   # ", " ##  "}},
    {'.', {"     ", "     ", "     ", "     ", "     ", " ##  ", " ##  "}},
    {',', {"     ", "     ", "     ", "     ", " ##  ", "  #  ", " #   "}},
    {'-', {"     ", "     ", "     ", "#####", "     ", "     ", "     "}},
    {'%', {"##   ", "##  #", "   # ", "  #  ", " #   ", "#  ##", "   ##"}},
    {'(', {"   # ", "  #  ", " #   ", " #   ", " #   ", "  #  ", "   # "}},
    {')', {" #   ", "  #  ", "   # ", "   # ", "   # ", "  #  ", " #   "}},
    {'a', {"     ", "     ", " ### ", "    #", " ####", "#   #", " ####"}},
    {'c', {"     ", "     ", " ### ", "#    ", "#    ", "#   #", " ### "}},
    {'e', {"     ", "     ", " ### ", "#   #", "#####", "#    ", " ### "}},
    {'g', {"     ", " ####", "#   #", "#   #", " ####", "    #", " ### "}},
    {'i', {"  #  ", "     ", " ##  ", "  #  ", "  #  ", "  #  ", " ### "}},
    {'l', {" ##  ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "}},
    {'n', {"     ", "     ", "# ## ", "##  #", "#   #", "#   #", "#   #"}},
    {'o', {"     ", "     ", " ### ", "#   #", "#   #", "#   #", " ### "}},
    {'r', {"     ", "     ", "# ## ", "##  #", "#    ", "#    ", "#    "}},
    {'s', {"     ", "     ", " ####", "#    ", " ### ", "    #", "#### "}},
    {'u', {"     ", "     ", "#   #", "#   #", "#   #", "#  ##", " ## #"}},
    {'x', {"     ", "     ", "#   #", " # # ", "  #  ", " # # ", "#   #"}},
};

const Glyph* glyphOf(char c) {
  for (const Glyph& g : kFont)
    if (g.c == c) return &g;
  return nullptr;
}

}  // namespace

RgbImage::RgbImage(int width, int height, Rgb8 fill) : width_(width), height_(height) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("an image needs a positive size");
  bytes_.resize(size_t(width) * height * 3);
  for (size_t i = 0; i < bytes_.size(); i += 3) {
    bytes_[i] = fill.r;
    bytes_[i + 1] = fill.g;
    bytes_[i + 2] = fill.b;
  }
}

Rgb8 RgbImage::at(int x, int y) const {
  const size_t i = (size_t(y) * width_ + x) * 3;
  return {bytes_.at(i), bytes_.at(i + 1), bytes_.at(i + 2)};
}

void RgbImage::set(int x, int y, Rgb8 c) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
  const size_t i = (size_t(y) * width_ + x) * 3;
  bytes_[i] = c.r;
  bytes_[i + 1] = c.g;
  bytes_[i + 2] = c.b;
}

void RgbImage::fillRect(int x0, int y0, int x1, int y1, Rgb8 c) {
  for (int y = std::max(0, y0); y < std::min(height_, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(width_, x1); ++x) set(x, y, c);
}

void RgbImage::line(double x0, double y0, double x1, double y1, Rgb8 c) {
  // Two samples per pixel along the longer axis: unbroken (at one, rounding can skip a pixel
  // where the step is exactly 1), one pixel wide.
  const int steps = std::max(1, 2 * int(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))));
  for (int k = 0; k <= steps; ++k) {
    const double t = double(k) / steps;
    set(int(std::floor(x0 + t * (x1 - x0))), int(std::floor(y0 + t * (y1 - y0))), c);
  }
}

void RgbImage::paste(const RgbImage& other, int x, int y) {
  for (int j = 0; j < other.height(); ++j)
    for (int i = 0; i < other.width(); ++i) set(x + i, y + j, other.at(i, j));
}

void RgbImage::text(int x, int y, std::string_view s, Rgb8 c, int scale) {
  for (const char ch : s) {
    if (const Glyph* g = glyphOf(ch))
      for (int row = 0; row < kGlyphHeight; ++row)
        for (int col = 0; col < kGlyphWidth; ++col)
          if (g->rows[row][col] == '#')
            fillRect(x + col * scale, y + row * scale, x + (col + 1) * scale, y + (row + 1) * scale, c);
    x += (kGlyphWidth + 1) * scale;
  }
}

int textWidth(std::string_view s, int scale) {
  return s.empty() ? 0 : int(s.size()) * (kGlyphWidth + 1) * scale - scale;
}

void writePng(const std::filesystem::path& path, const RgbImage& image) {
  if (image.width() <= 0 ||
      !stbi_write_png(path.c_str(), image.width(), image.height(), 3, image.bytes().data(), image.width() * 3))
    throw std::runtime_error(path.string() + ": cannot write the PNG");
}

RgbImage readPng(const std::filesystem::path& path) {
  int width = 0, height = 0, channels = 0;
  const std::unique_ptr<stbi_uc, void (*)(void*)> pixels(stbi_load(path.c_str(), &width, &height, &channels, 3),
                                                         stbi_image_free);
  if (!pixels) throw std::runtime_error(path.string() + ": cannot read the PNG: " + stbi_failure_reason());
  RgbImage image(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const stbi_uc* p = pixels.get() + (size_t(y) * width + x) * 3;
      image.set(x, y, {p[0], p[1], p[2]});
    }
  return image;
}

}  // namespace rad
