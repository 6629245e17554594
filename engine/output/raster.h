#pragma once
// An 8-bit sRGB image to draw the report's pictures on: rectangles, lines, a 5 × 7 pixel font
// for lux labels, and PNG writing through stb_image_write (the encoder the lightmaps use).
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

namespace rad {

struct Rgb8 {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb8&) const = default;
};

class RgbImage {
 public:
  RgbImage() = default;
  RgbImage(int width, int height, Rgb8 fill = {255, 255, 255});

  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

  Rgb8 at(int x, int y) const;
  void set(int x, int y, Rgb8 c);  // ignores pixels outside the image
  void fillRect(int x0, int y0, int x1, int y1, Rgb8 c);  // [x0, x1) × [y0, y1), clipped
  void line(double x0, double y0, double x1, double y1, Rgb8 c);
  void paste(const RgbImage& other, int x, int y);
  // Text in the built-in font, `scale` pixels per font pixel; characters it lacks are blank.
  void text(int x, int y, std::string_view s, Rgb8 c, int scale = 1);

 private:
  int width_ = 0, height_ = 0;
  std::vector<uint8_t> bytes_;
};

constexpr int kGlyphWidth = 5, kGlyphHeight = 7;
// Width in pixels of `s` in the font at `scale` (one blank column between characters).
int textWidth(std::string_view s, int scale = 1);

// Throws std::runtime_error naming the file when it cannot be written or read.
void writePng(const std::filesystem::path& path, const RgbImage& image);
RgbImage readPng(const std::filesystem::path& path);

}  // namespace rad
