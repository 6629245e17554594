#include "engine/output/grid_plan.h"

#include <algorithm>
#include <limits>
#include <tuple>
#include <cmath>
#include <stdexcept>

namespace rad {
namespace {

using nlohmann::json;
using V3 = std::array<double, 3>;

constexpr int kMargin = 24;
constexpr double kPlanPixels = 560.0;  // the longer side of the drawn area
constexpr int kMinWidth = 420;         // room for the legend's labels
const Rgb8 kInk{0, 0, 0};
const Rgb8 kPaper{255, 255, 255};

V3 vec3(const json& j, const V3& fallback) {
  if (!j.is_array() || j.size() != 3) return fallback;
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

V3 unit(const V3& a) {
  const double n = std::sqrt(dot(a, a));
  return n > 0.0 ? V3{a[0] / n, a[1] / n, a[2] / n} : a;
}

// Plane coordinates (metres along u and v from the first point).
std::array<double, 2> planeCoords(const GridValues& g, const V3& p) {
  const V3 d{p[0] - g.origin[0], p[1] - g.origin[1], p[2] - g.origin[2]};
  return {dot(d, unit(g.u)), dot(d, unit(g.v))};
}

double niceCeil(double v) {
  if (!(v > 0.0) || !std::isfinite(v)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= v * (1 - 1e-12)) return m * p;
  return 10.0 * p;
}

// The edges of a lattice square where the level crosses, by case (corners a = (i, j) bit 1,
// b = (i+1, j) bit 2, c = (i+1, j+1) bit 4, d = (i, j+1) bit 8; edges 0 a–b, 1 b–c, 2 d–c, 3 a–d).
struct EdgePair {
  int from, to;
};
std::vector<EdgePair> caseEdges(int index, bool centre_above) {
  switch (index) {
    case 1: case 14: return {{3, 0}};
    case 2: case 13: return {{0, 1}};
    case 3: case 12: return {{3, 1}};
    case 4: case 11: return {{1, 2}};
    case 6: case 9: return {{0, 2}};
    case 7: case 8: return {{3, 2}};
    case 5: return centre_above ? std::vector<EdgePair>{{0, 1}, {2, 3}} : std::vector<EdgePair>{{3, 0}, {1, 2}};
    case 10: return centre_above ? std::vector<EdgePair>{{3, 0}, {1, 2}} : std::vector<EdgePair>{{0, 1}, {2, 3}};
    default: return {};
  }
}

// The label's place: the segment nearest the middle of the level's segments, so that it sits on
// the line rather than at a corner of the plan.
const IsoSegment& labelSegment(const std::vector<IsoSegment>& segments) {
  double ci = 0, cj = 0;
  for (const auto& s : segments) ci += s.i0 + s.i1, cj += s.j0 + s.j1;
  ci /= 2.0 * segments.size();
  cj /= 2.0 * segments.size();
  const auto distance = [&](const IsoSegment& s) {
    return std::hypot(0.5 * (s.i0 + s.i1) - ci, 0.5 * (s.j0 + s.j1) - cj);
  };
  return *std::min_element(segments.begin(), segments.end(),
                           [&](const IsoSegment& a, const IsoSegment& b) { return distance(a) < distance(b); });
}

}  // namespace

GridValues gridValues(const json& grid, const json& lighting) {
  GridValues g;
  g.name = grid.value("name", std::string("grid"));
  g.nu = grid.value("nu", 0);
  g.nv = grid.value("nv", 0);
  if (const auto s = grid.find("spacing_m"); s != grid.end() && s->is_array() && s->size() == 2)
    g.pu = (*s)[0].get<double>(), g.pv = (*s)[1].get<double>();
  g.origin = vec3(grid.value("origin", json()), g.origin);
  g.u = vec3(grid.value("u", json()), g.u);
  g.v = vec3(grid.value("v", json()), g.v);
  // A point left out (outside an L-shaped room, inside a task area's surrounding band) is null.
  for (const json& x : grid.value("lux", json::array()))
    g.lux.push_back(x.is_number() ? x.get<double>() : std::numeric_limits<double>::quiet_NaN());
  if (g.nu <= 0 || g.nv <= 0 || g.lux.size() != size_t(g.nu) * size_t(g.nv))
    throw std::runtime_error("grid '" + g.name + "': " + std::to_string(g.lux.size()) + " lux values for " +
                             std::to_string(g.nu) + " x " + std::to_string(g.nv) + " points");
  // A room's outline is a floor plan: it is drawn on horizontal grids only.
  const json room = grid.value("room", json());
  if (room.is_string() && grid.value("kind", std::string("horizontal")) == "horizontal")
    for (const json& r : lighting.value("rooms", json::array()))
      if (r.value("name", std::string()) == room.get<std::string>())
        for (const json& p : r.value("outline", json::array())) g.outline.push_back(vec3(p, g.origin));
  return g;
}

std::vector<IsoSegment> isoluxSegments(const GridValues& g, double level) {
  std::vector<IsoSegment> out;
  const auto value = [&](int i, int j) { return g.lux[size_t(j) * g.nu + i]; };
  for (int j = 0; j + 1 < g.nv; ++j)
    for (int i = 0; i + 1 < g.nu; ++i) {
      const double a = value(i, j), b = value(i + 1, j), c = value(i + 1, j + 1), d = value(i, j + 1);
      if (!std::isfinite(a + b + c + d)) continue;  // a cell with a point left out has no lines
      const int index = (a >= level) | (b >= level) << 1 | (c >= level) << 2 | (d >= level) << 3;
      const auto cross = [&](double lo, double hi) { return hi == lo ? 0.5 : std::clamp((level - lo) / (hi - lo), 0.0, 1.0); };
      const auto edgePoint = [&](int edge) -> std::array<double, 2> {
        switch (edge) {
          case 0: return {i + cross(a, b), double(j)};
          case 1: return {double(i + 1), j + cross(b, c)};
          case 2: return {i + cross(d, c), double(j + 1)};
          default: return {double(i), j + cross(a, d)};
        }
      };
      for (const EdgePair& e : caseEdges(index, 0.25 * (a + b + c + d) >= level)) {
        const auto p = edgePoint(e.from), q = edgePoint(e.to);
        out.push_back({p[0], p[1], q[0], q[1]});
      }
    }
  return out;
}

LuxScale planScale(const GridValues& g) {
  double largest = 0.0;
  for (const double x : g.lux)
    if (std::isfinite(x)) largest = std::max(largest, x);
  return {0.0, niceCeil(largest), false};
}

GridPlan drawGridPlan(const GridValues& g) {
  // The drawn extent: the cells (point (i, j) at origin + (i + ½) pu u + (j + ½) pv v), and the
  // outline where it reaches further.
  double a0 = 0.0, a1 = g.nu * g.pu, b0 = 0.0, b1 = g.nv * g.pv;
  for (const auto& p : g.outline) {
    const auto ab = planeCoords(g, p);
    a0 = std::min(a0, ab[0]), a1 = std::max(a1, ab[0]), b0 = std::min(b0, ab[1]), b1 = std::max(b1, ab[1]);
  }
  const double ppm = kPlanPixels / std::max({a1 - a0, b1 - b0, 1e-6});
  const int plan_w = int(std::ceil((a1 - a0) * ppm)), plan_h = int(std::ceil((b1 - b0) * ppm));
  const int width = std::max(kMinWidth, plan_w + 2 * kMargin);
  GridPlan plan;
  plan.scale = planScale(g);
  plan.cell_u_px = g.pu * ppm;
  plan.cell_v_px = g.pv * ppm;
  const double left = 0.5 * (width - plan_w);
  plan.x0 = left - a0 * ppm;
  plan.y0 = kMargin - b0 * ppm;
  plan.legend_top = plan_h + 2 * kMargin;
  plan.image = RgbImage(width, plan.legend_top + legendHeight(), kPaper);
  RgbImage& img = plan.image;
  // Each pixel of the cells coloured by the lux interpolated bilinearly between the points (the
  // cell centres), constant beyond the outer ones: flat cells read as the blocks they are not.
  const int px0 = int(std::lround(plan.x0)), py0 = int(std::lround(plan.y0));
  const int px1 = int(std::lround(plan.x0 + g.nu * plan.cell_u_px)), py1 = int(std::lround(plan.y0 + g.nv * plan.cell_v_px));
  for (int y = py0; y < py1; ++y)
    for (int x = px0; x < px1; ++x) {
      const double fi = std::clamp((x + 0.5 - plan.x0) / plan.cell_u_px - 0.5, 0.0, double(g.nu - 1));
      const double fj = std::clamp((y + 0.5 - plan.y0) / plan.cell_v_px - 0.5, 0.0, double(g.nv - 1));
      const int i = std::min(int(fi), std::max(g.nu - 2, 0)), j = std::min(int(fj), std::max(g.nv - 2, 0));
      const int i1 = std::min(i + 1, g.nu - 1), j1 = std::min(j + 1, g.nv - 1);
      const double a = fi - i, b = fj - j;
      // The corners left out (null) drop from the weights; nothing left, the paper shows.
      double lux = 0.0, weight = 0.0;
      for (const auto& [ii, jj, w] : {std::tuple{i, j, (1 - a) * (1 - b)}, std::tuple{i1, j, a * (1 - b)},
                                     std::tuple{i, j1, (1 - a) * b}, std::tuple{i1, j1, a * b}}) {
        const double v = g.lux[size_t(jj) * g.nu + ii];
        if (std::isfinite(v) && w > 0.0) lux += w * v, weight += w;
      }
      const bool nearest_left_out = !std::isfinite(g.lux[size_t(std::lround(fj)) * g.nu + size_t(std::lround(fi))]);
      if (weight > 0.0 && !nearest_left_out) img.fillRect(x, y, x + 1, y + 1, falseColour(lux / weight, plan.scale));
    }
  const auto px = [&](double i, double j) {
    return std::array<double, 2>{plan.x0 + (i + 0.5) * plan.cell_u_px, plan.y0 + (j + 0.5) * plan.cell_v_px};
  };
  for (size_t k = 0; k < g.outline.size() && g.outline.size() > 1; ++k) {
    const auto p = planeCoords(g, g.outline[k]), q = planeCoords(g, g.outline[(k + 1) % g.outline.size()]);
    img.line(left + (p[0] - a0) * ppm, kMargin + (p[1] - b0) * ppm, left + (q[0] - a0) * ppm,
             kMargin + (q[1] - b0) * ppm, kInk);
  }
  for (const double level : legendTicks(plan.scale)) {
    if (level <= plan.scale.min || level >= plan.scale.max) continue;
    const std::vector<IsoSegment> segments = isoluxSegments(g, level);
    if (segments.empty()) continue;
    for (const auto& s : segments) {
      const auto p = px(s.i0, s.j0), q = px(s.i1, s.j1);
      img.line(p[0], p[1], q[0], q[1], kInk);
    }
    const IsoSegment& s = labelSegment(segments);
    const auto m = px(0.5 * (s.i0 + s.i1), 0.5 * (s.j0 + s.j1));
    const std::string label = formatLux(level);
    const int w = textWidth(label, 2), h = 2 * kGlyphHeight;
    const int x = int(m[0]) - w / 2, y = int(m[1]) - h / 2;
    img.fillRect(x - 2, y - 2, x + w + 2, y + h + 2, kPaper);
    img.text(x, y, label, kInk, 2);
  }
  img.paste(legendImage(width, plan.scale), 0, plan.legend_top);
  return plan;
}

}  // namespace rad
