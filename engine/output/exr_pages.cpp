#include "engine/output/exr_pages.h"

#include "engine/output/lightmap_png.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <optional>

namespace rad {
namespace {

constexpr int kFreeDilation = 2 * Atlas::kPadding;  // free page texels filled beyond a cell

float cleanValue(double v) {
  if (!std::isfinite(v) || v < 0.0) return 0.0f;
  return static_cast<float>(std::min<double>(v, std::numeric_limits<float>::max()));
}

double cross2(const Vec2& a, const Vec2& b) { return a.x * b.y - a.y * b.x; }

bool insideTriangle(const std::array<Vec2, 3>& tri, const Vec2& p) {
  const double d0 = cross2(tri[1] - tri[0], p - tri[0]);
  const double d1 = cross2(tri[2] - tri[1], p - tri[1]);
  const double d2 = cross2(tri[0] - tri[2], p - tri[2]);
  const bool has_neg = d0 < 0 || d1 < 0 || d2 < 0;
  const bool has_pos = d0 > 0 || d1 > 0 || d2 > 0;
  return !(has_neg && has_pos);
}

Vec2 closestOnSegment(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

Vec2 closestOnTriangle(const std::array<Vec2, 3>& tri, const Vec2& p) {
  if (insideTriangle(tri, p)) return p;
  Vec2 best = tri[0];
  double best_d = std::numeric_limits<double>::infinity();
  for (int e = 0; e < 3; ++e) {
    const Vec2 q = closestOnSegment(tri[e], tri[(e + 1) % 3], p);
    const double d = glm::dot(q - p, q - p);
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  }
  return best;
}

// Separating-axis test of a triangle against the box [lo, hi] (with a small tolerance, so
// that a triangle that only touches a texel's edge does not claim it).
bool overlapsBox(const std::array<Vec2, 3>& tri, const Vec2& lo, const Vec2& hi) {
  constexpr double eps = 1e-9;
  const Vec2 tmin = glm::min(tri[0], glm::min(tri[1], tri[2]));
  const Vec2 tmax = glm::max(tri[0], glm::max(tri[1], tri[2]));
  if (tmin.x >= hi.x - eps || tmax.x <= lo.x + eps || tmin.y >= hi.y - eps ||
      tmax.y <= lo.y + eps)
    return false;
  const std::array<Vec2, 4> corners{lo, Vec2(hi.x, lo.y), hi, Vec2(lo.x, hi.y)};
  for (int e = 0; e < 3; ++e) {
    const Vec2 a = tri[e];
    const Vec2 edge = tri[(e + 1) % 3] - a;
    const Vec2 axis(-edge.y, edge.x);
    const double third = glm::dot(tri[(e + 2) % 3] - a, axis);
    double box_min = std::numeric_limits<double>::infinity();
    double box_max = -box_min;
    for (const Vec2& c : corners) {
      const double d = glm::dot(c - a, axis);
      box_min = std::min(box_min, d);
      box_max = std::max(box_max, d);
    }
    const double scale = glm::length(axis) * eps;
    if (third >= 0 ? box_max <= scale : box_min >= -scale) return false;
  }
  return true;
}

// Per-texel state of one chart while it is rendered.
struct ChartTexel {
  uint8_t inside_samples = 0;  // bit k: sub-sample k lies inside the polygon
  bool overlaps = false;       // the texel's square meets the polygon
  bool centre_inside = false;  // the texel's centre lies inside the polygon
  Vec2 fallback{0.0};          // a frame point inside texel and polygon (texel units)
};

constexpr std::array<Vec2, 4> kSubSamples{Vec2(0.25, 0.25), Vec2(0.75, 0.25), Vec2(0.25, 0.75),
                                          Vec2(0.75, 0.75)};

std::vector<ChartTexel> classifyTexels(const Polygon& polygon, const Chart& chart) {
  std::vector<ChartTexel> texels(static_cast<size_t>(chart.width) * chart.height);
  if (polygon.local_tris.empty()) {  // no outline known: the whole frame is the polygon
    for (ChartTexel& t : texels) t = {0xF, true, true, Vec2(0.5)};
    for (int j = 0; j < chart.height; ++j)
      for (int i = 0; i < chart.width; ++i)
        texels[static_cast<size_t>(j) * chart.width + i].fallback = Vec2(i + 0.5, j + 0.5);
    return texels;
  }
  const Vec2 scale(chart.width, chart.height);
  for (const auto& local : polygon.local_tris) {
    const std::array<Vec2, 3> tri{local[0] * scale, local[1] * scale, local[2] * scale};
    const Vec2 lo = glm::min(tri[0], glm::min(tri[1], tri[2]));
    const Vec2 hi = glm::max(tri[0], glm::max(tri[1], tri[2]));
    const int i0 = std::clamp(static_cast<int>(std::floor(lo.x)), 0, chart.width - 1);
    const int i1 = std::clamp(static_cast<int>(std::floor(hi.x)), 0, chart.width - 1);
    const int j0 = std::clamp(static_cast<int>(std::floor(lo.y)), 0, chart.height - 1);
    const int j1 = std::clamp(static_cast<int>(std::floor(hi.y)), 0, chart.height - 1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const Vec2 box_lo(i, j);
        if (!overlapsBox(tri, box_lo, box_lo + Vec2(1.0))) continue;
        ChartTexel& t = texels[static_cast<size_t>(j) * chart.width + i];
        for (size_t k = 0; k < kSubSamples.size(); ++k)
          if (insideTriangle(tri, box_lo + kSubSamples[k])) t.inside_samples |= uint8_t(1u << k);
        if (!t.overlaps) t.fallback = closestOnTriangle(tri, box_lo + Vec2(0.5));
        t.centre_inside = t.centre_inside || insideTriangle(tri, box_lo + Vec2(0.5));
        t.overlaps = true;
      }
  }
  return texels;
}

// The site a texel stands for: its centre when that lies in the polygon, else the point of the
// polygon nearest to it in the texel; and its sub-samples inside the polygon.
TexelSite siteOf(const Chart& chart, int i, int j, const ChartTexel& texel) {
  const Vec2 inv(1.0 / chart.width, 1.0 / chart.height);
  TexelSite site;
  site.st = (texel.centre_inside ? Vec2(i + 0.5, j + 0.5) : texel.fallback) * inv;
  for (size_t k = 0; k < kSubSamples.size(); ++k)
    if (texel.inside_samples & (1u << k)) site.sub[site.sub_count++] = (Vec2(i, j) + kSubSamples[k]) * inv;
  if (site.sub_count == 0) site.st = texel.fallback * inv;
  return site;
}

// Breadth-first flood from the filled texels of the region [x0, x1) × [y0, y1): every
// unfilled texel reached within `max_steps` 8-neighbour steps copies its nearest filled one.
void floodFill(LightmapImage& page, std::vector<uint8_t>& filled, int x0, int y0, int x1, int y1,
               int max_steps) {
  std::deque<std::pair<int, int>> frontier;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      if (filled[static_cast<size_t>(y) * page.width + x]) frontier.emplace_back(x, y);
  for (int step = 0; step < max_steps && !frontier.empty(); ++step) {
    std::deque<std::pair<int, int>> next;
    for (const auto& [x, y] : frontier) {
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < x0 || ny < y0 || nx >= x1 || ny >= y1) continue;
          uint8_t& f = filled[static_cast<size_t>(ny) * page.width + nx];
          if (f) continue;
          f = 1;
          page.set(nx, ny, page.at(x, y));
          next.emplace_back(nx, ny);
        }
    }
    frontier = std::move(next);
  }
}

void renderChart(const Polygon& polygon, const TexelIrradiance& source, const Chart& chart,
                 LightmapImage& page, std::vector<uint8_t>& filled) {
  const std::vector<ChartTexel> texels = classifyTexels(polygon, chart);
  const bool any_inside =
      std::any_of(texels.begin(), texels.end(), [](const ChartTexel& t) { return t.overlaps; });
  std::vector<TexelSite> sites;
  std::vector<std::pair<int, int>> where;
  for (int j = 0; j < chart.height; ++j)
    for (int i = 0; i < chart.width; ++i) {
      ChartTexel t = texels[static_cast<size_t>(j) * chart.width + i];
      if (!t.overlaps && any_inside) continue;
      if (!any_inside) t = {0xF, true, true, Vec2(i + 0.5, j + 0.5)};  // degenerate outline
      sites.push_back(siteOf(chart, i, j, t));
      where.emplace_back(chart.x + i, chart.y + j);
    }
  const std::vector<Rgb> values = source.evaluate(chart.surface, sites);
  for (size_t k = 0; k < sites.size(); ++k) {
    const auto [x, y] = where[k];
    page.set(x, y, values[k]);
    filled[static_cast<size_t>(y) * page.width + x] = 1;
  }
  // The chart's own cell: frame texels outside the polygon, then the padding ring.
  const int p = Atlas::kPadding;
  const int x0 = std::max(chart.x - p, 0), y0 = std::max(chart.y - p, 0);
  const int x1 = std::min(chart.x + chart.width + p, page.width);
  const int y1 = std::min(chart.y + chart.height + p, page.height);
  floodFill(page, filled, x0, y0, x1, y1, std::max(x1 - x0, y1 - y0));
}

}  // namespace

void LightmapImage::set(int x, int y, const Rgb& c) {
  const size_t i = index(x, y);
  rgb[i] = cleanValue(c.r);
  rgb[i + 1] = cleanValue(c.g);
  rgb[i + 2] = cleanValue(c.b);
}

std::string lightmapFolder(const std::string& group) { return group.empty() ? "lightmaps/" : "lightmaps/" + group + "/"; }

std::string lightmapPageUri(int page, const std::string& group) {
  char name[32];
  std::snprintf(name, sizeof(name), "page_%03d.exr", page);
  return lightmapFolder(group) + name;
}

LightmapImage renderLightmapPage(const std::vector<Polygon>& polygons, const Solution& solution,
                                 const Atlas& atlas, int page, const TexelIrradiance& source) {
  const int size = atlas.pageSize();
  LightmapImage image(size, size);
  std::vector<uint8_t> filled(size_t(size) * size, 0);
  std::vector<const Chart*> charts;
  for (const Chart& chart : atlas.charts())
    if (chart.page == page) charts.push_back(&chart);
  // Charts own disjoint cells of their page, so they render in parallel.
  tbb::parallel_for(size_t(0), charts.size(), [&](size_t c) {
    const Chart& chart = *charts[c];
    const Polygon& polygon = polygons.at(solution.surfaces.at(chart.surface).polygon);
    renderChart(polygon, source, chart, image, filled);
  });
  floodFill(image, filled, 0, 0, size, size, kFreeDilation);
  return image;
}

LightmapImage renderLightmapPage(const std::vector<Polygon>& polygons, const Solution& solution,
                                 const Atlas& atlas, int page) {
  return renderLightmapPage(polygons, solution, atlas, page, ElementTexels(solution));
}

std::vector<LightmapImage> renderLightmapPages(const std::vector<Polygon>& polygons, const Solution& solution,
                                               const Atlas& atlas, const TexelIrradiance& source) {
  std::vector<LightmapImage> pages;
  for (int p = 0; p < atlas.pageCount(); ++p) pages.push_back(renderLightmapPage(polygons, solution, atlas, p, source));
  return pages;
}

std::vector<LightmapImage> renderLightmapPages(const std::vector<Polygon>& polygons,
                                               const Solution& solution, const Atlas& atlas) {
  std::vector<LightmapImage> pages;
  const ElementTexels source(solution);
  for (int p = 0; p < atlas.pageCount(); ++p) pages.push_back(renderLightmapPage(polygons, solution, atlas, p, source));
  return pages;
}

namespace {

// Writes one page's EXR and RGBM PNG.
LightmapPageFiles writePage(const std::filesystem::path& out_dir, const LightmapImage& image, int page,
                            const std::string& group) {
  std::filesystem::create_directories(out_dir / lightmapFolder(group));
  LightmapPageFiles files;
  files.hdr = lightmapPageUri(page, group);
  files.encoded = lightmapRgbmUri(page, group);
  files.width = image.width;
  files.height = image.height;
  writeExr(out_dir / files.hdr, image);
  files.range = writeRgbmPng(out_dir / files.encoded, image);
  return files;
}

}  // namespace

std::vector<LightmapPageFiles> writeLightmapPages(const std::vector<Polygon>& polygons,
                                                  const Solution& solution, const Atlas& atlas,
                                                  const std::filesystem::path& out_dir) {
  return writeLightmapPages(polygons, solution, atlas, out_dir, ElementTexels(solution));
}

std::vector<LightmapPageFiles> writeLightmapPages(const std::vector<Polygon>& polygons, const Solution& solution,
                                                  const Atlas& atlas, const std::filesystem::path& out_dir,
                                                  const TexelIrradiance& source, const std::string& group) {
  std::vector<LightmapPageFiles> pages;
  // One page in memory at a time: a page is 48 MiB of float texels at 2048².
  for (int p = 0; p < atlas.pageCount(); ++p)
    pages.push_back(writePage(out_dir, renderLightmapPage(polygons, solution, atlas, p, source), p, group));
  return pages;
}

GroupedPages writeGroupedLightmapPages(const std::vector<Polygon>& polygons, const Atlas& atlas,
                                       const std::filesystem::path& out_dir,
                                       const std::vector<GroupTexelSource>& groups) {
  GroupedPages out;
  for (const GroupTexelSource& g : groups) out.groups.push_back({g.name, {}});
  for (int p = 0; p < atlas.pageCount(); ++p) {
    LightmapImage sum(atlas.pageSize(), atlas.pageSize());
    for (size_t g = 0; g < groups.size(); ++g) {
      const LightmapImage image = renderLightmapPage(polygons, *groups[g].solution, atlas, p, *groups[g].texels);
      // Summed as the stored floats, so the sum page is the sum of the group pages' texels.
      for (size_t i = 0; i < sum.rgb.size(); ++i) sum.rgb[i] += image.rgb[i];
      out.groups[g].pages.push_back(writePage(out_dir, image, p, groups[g].folder));
    }
    out.sum.push_back(writePage(out_dir, sum, p, ""));
  }
  return out;
}

void writeExr(const std::filesystem::path& path, const LightmapImage& image) {
  for (float v : image.rgb)
    if (!std::isfinite(v)) throw std::logic_error(path.string() + ": non-finite texel");
  try {
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const char* name : {"R", "G", "B"}) header.channels().insert(name, Imf::Channel(Imf::FLOAT));
    Imf::FrameBuffer fb;
    const size_t xs = 3 * sizeof(float), ys = xs * image.width;
    char* base = reinterpret_cast<char*>(const_cast<float*>(image.rgb.data()));
    fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
    fb.insert("G", Imf::Slice(Imf::FLOAT, base + sizeof(float), xs, ys));
    fb.insert("B", Imf::Slice(Imf::FLOAT, base + 2 * sizeof(float), xs, ys));
    Imf::OutputFile file(path.c_str(), header);
    file.setFrameBuffer(fb);
    file.writePixels(image.height);
  } catch (const std::exception& e) {
    throw std::runtime_error(path.string() + ": cannot write EXR: " + e.what());
  }
}

LightmapImage readExr(const std::filesystem::path& path) {
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    LightmapImage image(dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1);
    const size_t xs = 3 * sizeof(float), ys = xs * image.width;
    // Slices are addressed relative to the data window's origin.
    char* base = reinterpret_cast<char*>(image.rgb.data()) -
                 (static_cast<ptrdiff_t>(dw.min.x) * xs + static_cast<ptrdiff_t>(dw.min.y) * ys);
    Imf::FrameBuffer fb;
    fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
    fb.insert("G", Imf::Slice(Imf::FLOAT, base + sizeof(float), xs, ys));
    fb.insert("B", Imf::Slice(Imf::FLOAT, base + 2 * sizeof(float), xs, ys));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return image;
  } catch (const std::exception& e) {
    throw std::runtime_error(path.string() + ": cannot read EXR: " + e.what());
  }
}

std::map<std::string, std::string> exrChannelTypes(const std::filesystem::path& path) {
  try {
    Imf::InputFile file(path.c_str());
    std::map<std::string, std::string> types;
    const Imf::ChannelList& channels = file.header().channels();
    for (auto it = channels.begin(); it != channels.end(); ++it)
      types[it.name()] = it.channel().type == Imf::FLOAT  ? "float"
                         : it.channel().type == Imf::HALF ? "half"
                                                          : "uint";
    return types;
  } catch (const std::exception& e) {
    throw std::runtime_error(path.string() + ": cannot read EXR: " + e.what());
  }
}

}  // namespace rad
