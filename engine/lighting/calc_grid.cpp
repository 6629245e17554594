#include "engine/lighting/calc_grid.h"

#include "engine/lighting/grid_spacing.h"

#include <algorithm>
#include <cctype>

namespace rad {

size_t CalcGrid::insideCount() const {
  return static_cast<size_t>(std::count(inside.begin(), inside.end(), char{1}));
}

CalcGrid rectangleGrid(const Vec3& origin, const Vec3& side_u, const Vec3& side_v, std::optional<double> spacing_u,
                       std::optional<double> spacing_v) {
  const double lu = glm::length(side_u), lv = glm::length(side_v);
  const GridCells cells = gridCells(lu, lv, spacing_u, spacing_v);
  CalcGrid g;
  g.origin = origin;
  g.u = side_u / lu;
  g.v = side_v / lv;
  g.normal = glm::normalize(glm::cross(side_u, side_v));
  g.nu = cells.nu;
  g.nv = cells.nv;
  g.pu = cells.pu;
  g.pv = cells.pv;
  g.inside.assign(g.size(), 1);
  return g;
}

std::string safeGridFileName(const std::string& name) {
  std::string out;
  for (const char c : name) {
    const auto uc = static_cast<unsigned char>(c);
    out += std::isalnum(uc) || c == '-' || c == '_' || c == '.' ? c : '_';
  }
  if (out.empty() || out.front() == '.') out.insert(out.begin(), '_');
  return out;
}

}  // namespace rad
