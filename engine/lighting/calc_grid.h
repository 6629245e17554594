#pragma once
// A calculation grid: a rectangle of cells whose centres are the points where illuminance is
// computed, some of which may be left out (outside an L-shaped room, inside a task area when the
// grid is its surrounding band).
#include "engine/core/types.h"
#include "engine/lighting/lighting_options.h"

#include <optional>
#include <string>
#include <vector>

namespace rad {

struct CalcGrid {
  std::string name;
  std::optional<std::string> room;
  GridKind kind = GridKind::horizontal;
  std::string source = "automatic";  // "automatic", "spec" or "gltf"
  bool task_area = false;
  double height_m = 0.0;  // above the room's floor (or the world's 0 when no room is known)
  Vec3 origin{0.0};       // a corner of the rectangle
  Vec3 u{1.0, 0.0, 0.0};  // unit sides
  Vec3 v{0.0, 0.0, 1.0};
  Vec3 normal{0.0, 1.0, 0.0};  // the side whose illuminance is computed (up for cylindrical)
  double pu = 1.0, pv = 1.0;   // cell sizes along u and v
  int nu = 1, nv = 1;
  std::vector<char> inside;    // nv rows of nu: 1 where the point is computed

  // Point (i, j) = origin + (i + ½)·pu·u + (j + ½)·pv·v; index j·nu + i.
  Vec3 point(int i, int j) const { return origin + (i + 0.5) * pu * u + (j + 0.5) * pv * v; }
  size_t size() const { return static_cast<size_t>(nu) * static_cast<size_t>(nv); }
  size_t insideCount() const;
};

// The grid over a rectangle origin + a·side_u + b·side_v, every point inside, its cells sized as
// gridCells() gives (EN 12464-1's rule where a spacing is unset).
CalcGrid rectangleGrid(const Vec3& origin, const Vec3& side_u, const Vec3& side_v,
                       std::optional<double> spacing_u = std::nullopt, std::optional<double> spacing_v = std::nullopt);

// A file name from a grid's name: letters, digits, '-', '_' and '.' kept, anything else '_'.
std::string safeGridFileName(const std::string& name);

}  // namespace rad
