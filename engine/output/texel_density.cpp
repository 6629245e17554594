#include "engine/output/texel_density.h"

#include "engine/core/types.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

namespace rad {
namespace {

std::string number(double v) {
  std::ostringstream out;
  out.precision(4);
  out << v;
  return out.str();
}

// The density the bake asked for, when it asked for one.
std::optional<double> bakeRequest(const BakeOptions& options) {
  if (options.texel_density > 0.0) return options.texel_density;
  if (options.texel_size > 0.0) return 1.0 / options.texel_size;
  return std::nullopt;
}

RegionDensity emptyRow(uint32_t region, const std::vector<Region>& regions, const Atlas& atlas,
                       const BakeOptions& options) {
  RegionDensity row;
  row.region = region;
  row.node = region < regions.size() ? regions[region].node : "";
  const std::optional<double> own = region < regions.size() ? regions[region].texel_density : std::nullopt;
  row.requested = own ? own : bakeRequest(options);
  row.texels_per_m = own ? *own : 1.0 / atlas.texelSize();
  row.min_texels_per_m = std::numeric_limits<double>::infinity();
  return row;
}

// Relative slack for "below the request": the chart sizes come from ceil(length × density).
constexpr double kBelow = 1.0 - 1e-9;

void addChart(RegionDensity& row, const Chart& chart, const Frame& frame) {
  const double along_u = chart.width / std::max(glm::length(frame.u), 1e-300);
  const double along_v = chart.height / std::max(glm::length(frame.v), 1e-300);
  ++row.charts;
  row.texels += static_cast<size_t>(chart.width) * chart.height;
  row.min_texels_per_m = std::min({row.min_texels_per_m, along_u, along_v});
  row.max_texels_per_m = std::max({row.max_texels_per_m, along_u, along_v});
  if (row.requested && std::min(along_u, along_v) < *row.requested * kBelow) ++row.shrunk_charts;
}

}  // namespace

void checkTexelDensityOptions(const BakeOptions& options) {
  if (options.texel_size > 0.0 && options.texel_density > 0.0)
    throw InputError("texel_size (" + number(options.texel_size) + " m) and texel_density (" +
                     number(options.texel_density) +
                     " texels per metre) are both set; one is the other's inverse, give one");
}

std::vector<double> regionTexelDensities(const std::vector<Region>& regions) {
  std::vector<double> densities;
  for (const Region& r : regions) densities.push_back(r.texel_density.value_or(0.0));
  return densities;
}

std::vector<RegionDensity> densityByRegion(const Atlas& atlas, const std::vector<Polygon>& polygons,
                                           const Solution& solution, const std::vector<Region>& regions,
                                           const BakeOptions& options) {
  std::map<uint32_t, RegionDensity> rows;  // ordered by region: deterministic output
  for (const Chart& chart : atlas.charts()) {
    if (!chart.baked()) continue;
    const Polygon& polygon = polygons.at(solution.surfaces.at(chart.surface).polygon);
    auto it = rows.find(polygon.region);
    if (it == rows.end()) it = rows.emplace(polygon.region, emptyRow(polygon.region, regions, atlas, options)).first;
    addChart(it->second, chart, polygon.frame);
  }
  std::vector<RegionDensity> out;
  for (auto& [region, row] : rows) out.push_back(std::move(row));
  return out;
}

// Keys without a value are left out rather than null: scene.glb's writer drops nulls, and the
// two copies of the table should read the same.
nlohmann::json densityJson(const std::vector<RegionDensity>& rows) {
  nlohmann::json regions = nlohmann::json::array();
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const RegionDensity& r : rows) {
    lo = std::min(lo, r.min_texels_per_m);
    hi = std::max(hi, r.max_texels_per_m);
    nlohmann::json row = {{"region", r.region},         {"texels_per_m", r.texels_per_m},
                          {"min", r.min_texels_per_m},  {"max", r.max_texels_per_m},
                          {"charts", r.charts},         {"texels", r.texels},
                          {"shrunk_charts", r.shrunk_charts}};
    if (!r.node.empty()) row["node"] = r.node;
    if (r.requested) row["requested"] = *r.requested;
    regions.push_back(std::move(row));
  }
  nlohmann::json table = {{"unit", "texels_per_metre"}, {"regions", regions}};
  if (!rows.empty()) {
    table["min"] = lo;
    table["max"] = hi;
  }
  return table;
}

std::vector<std::string> densityWarnings(const std::vector<RegionDensity>& rows, int page_size) {
  std::vector<std::string> warnings;
  for (const RegionDensity& r : rows) {
    if (r.shrunk_charts == 0 || !r.requested) continue;
    const std::string who = r.node.empty() ? "the scene's default region" : "region '" + r.node + "'";
    warnings.push_back(who + ": " + std::to_string(r.shrunk_charts) + " of " + std::to_string(r.charts) +
                       " lightmap charts got fewer than the " + number(*r.requested) +
                       " texels per metre asked for (down to " + number(r.min_texels_per_m) +
                       ") to fit a " + std::to_string(page_size) + "-texel page");
  }
  return warnings;
}

}  // namespace rad
