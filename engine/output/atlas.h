#pragma once
// Lightmap atlas: one rectangular chart per surface (polygon side), covering the polygon's
// whole frame rectangle, shelf-packed into square pages with a padding ring around each chart.
//
// Texel convention: texel (i, j) of a chart of w × h texels samples the frame at
// s = (i + 0.5) / w, t = (j + 0.5) / h. Page texel (x, y) has its top-left corner at
// uv = (x, y) / page_size, glTF style: v = 0 is the first row of the image.
#include "engine/core/types.h"
#include "engine/options.h"
#include "engine/scene/polygon.h"
#include "engine/mesh/solution.h"

#include <cstdint>
#include <span>
#include <vector>

namespace rad {

struct Chart {
  uint32_t surface = 0;
  int page = 0;              // -1: the surface gets no lightmap (its region has bake: false)
  int x = 0, y = 0;          // top-left texel of the chart interior on its page
  int width = 1, height = 1;  // interior size in texels (the padding ring is outside)

  bool baked() const { return page >= 0; }
  bool containsTexel(int px, int py) const {
    return px >= x && px < x + width && py >= y && py < y + height;
  }
};

class Atlas {
 public:
  static constexpr int kPadding = 2;  // texels around each chart, filled by dilation

  // Deterministic: the same polygons, surfaces and options give the same atlas.
  // `region_density` (texels per metre, by Polygon::region; 0 or absent: the bake's) sizes the
  // charts of regions with a density of their own; such a chart too long for a page is shrunk
  // alone (its texels grow until it fits), where the bake's texel grows for every other chart.
  static Atlas build(const std::vector<Polygon>& polygons, const Solution& solution,
                     const BakeOptions& options, std::span<const double> region_density = {});

  // TEXCOORD_1 of frame point (s, t) of `surface` on the chart's page ((0, 0) without a chart).
  Vec2 uv(uint32_t surface, double s, double t) const;

  const Chart& chart(uint32_t surface) const { return charts_.at(surface); }
  const std::vector<Chart>& charts() const { return charts_; }  // indexed by surface
  int pageSize() const { return page_size_; }
  int pageCount() const { return page_count_; }
  double texelSize() const { return texel_size_; }  // metres: the bake's, for charts without a region density
  size_t texelCount() const;                        // chart interiors, all pages

 private:
  std::vector<Chart> charts_;
  int page_size_ = 0;
  int page_count_ = 0;
  double texel_size_ = 0.0;
};

// Chooses the bake's texel edge (metres): 1 / options.texel_density, options.texel_size, or
// about options.target_texels over the surfaces without a region density, enlarged where
// needed so that none of their charts (plus its padding) exceeds a page.
double chooseTexelSize(const std::vector<Polygon>& polygons, const Solution& solution,
                       const BakeOptions& options, std::span<const double> region_density = {});

// The density `surface`'s region asks for (texels per metre), 0 when it has none.
double regionDensityOf(const std::vector<Polygon>& polygons, const Solution& solution,
                       std::span<const double> region_density, uint32_t surface);

}  // namespace rad
