#include "engine/lighting/grid_illuminance.h"

#include "engine/output/points_series.h"

#include <cmath>
#include <numbers>

namespace rad {
namespace {

// The query's normals at one point: the grid's own, or the cylinder's horizontal directions.
std::vector<Vec3> normalsOf(const CalcGrid& g) {
  if (g.kind != GridKind::cylindrical) return {g.normal};
  std::vector<Vec3> out;
  for (int k = 0; k < kCylinderDirections; ++k) {
    const double a = 2.0 * std::numbers::pi * k / kCylinderDirections;
    out.emplace_back(std::cos(a), 0.0, std::sin(a));
  }
  return out;
}

}  // namespace

std::vector<double> gridIlluminance(const CalcGrid& grid, const Scene& scene, const std::vector<Polygon>& polygons,
                                    const Visibility& vis, const Solution& solution) {
  const std::vector<Vec3> normals = normalsOf(grid);
  std::vector<IlluminancePoint> points;
  std::vector<size_t> owner;
  for (int j = 0; j < grid.nv; ++j)
    for (int i = 0; i < grid.nu; ++i) {
      const size_t at = static_cast<size_t>(j * grid.nu + i);
      if (!grid.inside[at]) continue;
      for (const Vec3& n : normals) {
        points.push_back({grid.point(i, j), n});
        owner.push_back(at);
      }
    }
  std::vector<double> lux(grid.size(), 0.0);
  if (points.empty()) return lux;
  const std::vector<double> e = illuminanceAt(scene, polygons, vis, solution, points);
  for (size_t k = 0; k < e.size(); ++k) lux[owner[k]] += e[k] / static_cast<double>(normals.size());
  return lux;
}

}  // namespace rad
