#include "engine/output/atlas.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rad {
namespace {

const Frame& frameOf(const std::vector<Polygon>& polygons, const Solution& solution,
                     uint32_t surface) {
  return polygons.at(solution.surfaces.at(surface).polygon).frame;
}

int usableSide(const BakeOptions& options) {
  const int usable = options.lightmap_page_size - 2 * Atlas::kPadding;
  if (usable < 1) throw std::invalid_argument("lightmap_page_size is too small for the padding");
  return usable;
}

int texelsAlong(double length, double texel, int usable) {
  const double n = std::ceil(length / texel - 1e-9);
  return std::clamp(static_cast<int>(std::min(n, 1e9)), 1, usable);
}

// A chart's texel edge: its region's density, the texel grown (both ways alike) where the chart
// would not fit a page; without a region density, the bake's texel (already made to fit).
double chartTexel(const Frame& f, double density, double bake_texel, int usable) {
  if (!(density > 0.0)) return bake_texel;
  const double longest = std::max(glm::length(f.u), glm::length(f.v));
  return std::max(1.0 / density, longest / usable * (1.0 + 1e-12));
}

// Next-fit shelf packing of charts sorted by decreasing height: O(n log n) for the sort,
// O(n) for the placement, which matters at a million surfaces.
class ShelfPacker {
 public:
  explicit ShelfPacker(int page_size) : page_size_(page_size) {}

  void place(Chart& chart) {
    const int w = chart.width + 2 * Atlas::kPadding;
    const int h = chart.height + 2 * Atlas::kPadding;
    if (shelf_height_ == 0) shelf_height_ = h;  // first chart of a shelf sets its height
    if (x_ + w > page_size_) newShelf(h);
    if (y_ + h > page_size_) newPage(h);
    chart.page = page_;
    chart.x = x_ + Atlas::kPadding;
    chart.y = y_ + Atlas::kPadding;
    x_ += w;
  }
  int pageCount() const { return page_ + 1; }

 private:
  void newShelf(int h) {
    y_ += shelf_height_;
    x_ = 0;
    shelf_height_ = h;
  }
  void newPage(int h) {
    ++page_;
    x_ = 0;
    y_ = 0;
    shelf_height_ = h;
  }

  int page_size_;
  int page_ = 0;
  int x_ = 0, y_ = 0, shelf_height_ = 0;
};

// A page is not halved below this (nor is one smaller asked for made smaller).
constexpr int kSmallestShrunkPage = 256;

bool fitsOnOnePage(std::vector<Chart> charts, const std::vector<uint32_t>& order, int page_size) {
  ShelfPacker packer(page_size);
  for (uint32_t s : order) {
    Chart& c = charts[s];
    if (c.width + 2 * Atlas::kPadding > page_size || c.height + 2 * Atlas::kPadding > page_size) return false;
    packer.place(c);
    if (c.page > 0) return false;
  }
  return true;
}

// The page side: the largest allowed, halved while every chart still fits one page. The
// default texel budget (2^19 texels) fills about a third of a 2048² page, and a page of float
// RGB is the outputs' largest allocation (48 MiB at 2048², 12 MiB at 1024²), so most bakes
// write a quarter of the image for the same texels.
int pageSideFor(const std::vector<Chart>& charts, const std::vector<uint32_t>& order, int largest) {
  int side = largest;
  while (side / 2 >= kSmallestShrunkPage && fitsOnOnePage(charts, order, side / 2)) side /= 2;
  return side;
}

}  // namespace

double regionDensityOf(const std::vector<Polygon>& polygons, const Solution& solution,
                       std::span<const double> region_density, uint32_t surface) {
  const uint32_t region = polygons.at(solution.surfaces.at(surface).polygon).region;
  return region < region_density.size() ? region_density[region] : 0.0;
}

double chooseTexelSize(const std::vector<Polygon>& polygons, const Solution& solution,
                       const BakeOptions& options, std::span<const double> region_density) {
  const int usable = usableSide(options);
  double total_area = 0.0;
  double longest_edge = 0.0;
  for (uint32_t s = 0; s < solution.surfaces.size(); ++s) {
    if (!solution.surfaces[s].lightmap) continue;  // the texel budget goes to the lightmapped ones
    if (regionDensityOf(polygons, solution, region_density, s) > 0.0) continue;  // sized by its region
    const Frame& f = frameOf(polygons, solution, s);
    total_area += f.area();
    longest_edge = std::max({longest_edge, glm::length(f.u), glm::length(f.v)});
  }
  double texel = options.texel_density > 0.0 ? 1.0 / options.texel_density : options.texel_size;
  if (!(texel > 0.0)) {
    const double target = static_cast<double>(std::max<size_t>(options.target_texels, 1));
    texel = total_area > 0.0 ? std::sqrt(total_area / target) : 1.0;
  }
  // No chart may be wider or taller than a page less its padding.
  const double smallest_allowed = longest_edge / usable * (1.0 + 1e-12);
  texel = std::max(texel, smallest_allowed);
  return texel > 0.0 && std::isfinite(texel) ? texel : 1.0;
}

Atlas Atlas::build(const std::vector<Polygon>& polygons, const Solution& solution,
                   const BakeOptions& options, std::span<const double> region_density) {
  Atlas atlas;
  const int usable = usableSide(options);
  atlas.page_size_ = options.lightmap_page_size;
  atlas.texel_size_ = chooseTexelSize(polygons, solution, options, region_density);

  atlas.charts_.resize(solution.surfaces.size());
  for (uint32_t s = 0; s < atlas.charts_.size(); ++s) {
    const Frame& f = frameOf(polygons, solution, s);
    Chart& c = atlas.charts_[s];
    c.surface = s;
    if (!solution.surfaces[s].lightmap) {
      c.page = -1;
      c.width = c.height = 0;
      continue;
    }
    const double texel = chartTexel(f, regionDensityOf(polygons, solution, region_density, s), atlas.texel_size_, usable);
    c.width = texelsAlong(glm::length(f.u), texel, usable);
    c.height = texelsAlong(glm::length(f.v), texel, usable);
  }

  std::vector<uint32_t> order;
  for (uint32_t s = 0; s < atlas.charts_.size(); ++s)
    if (atlas.charts_[s].baked()) order.push_back(s);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const Chart& ca = atlas.charts_[a];
    const Chart& cb = atlas.charts_[b];
    if (ca.height != cb.height) return ca.height > cb.height;
    return ca.width > cb.width;
  });
  atlas.page_size_ = pageSideFor(atlas.charts_, order, options.lightmap_page_size);
  ShelfPacker packer(atlas.page_size_);
  for (uint32_t s : order) packer.place(atlas.charts_[s]);
  atlas.page_count_ = order.empty() ? 0 : packer.pageCount();
  return atlas;
}

Vec2 Atlas::uv(uint32_t surface, double s, double t) const {
  const Chart& c = charts_.at(surface);
  if (!c.baked()) return Vec2(0.0);
  const double size = page_size_;
  s = std::clamp(s, 0.0, 1.0);
  t = std::clamp(t, 0.0, 1.0);
  return {(c.x + s * c.width) / size, (c.y + t * c.height) / size};
}

size_t Atlas::texelCount() const {
  size_t n = 0;
  for (const Chart& c : charts_) n += static_cast<size_t>(c.width) * c.height;
  return n;
}

}  // namespace rad
