#include "tests/scenes/work_plane.h"

#include "engine/scene/gltf_import.h"

#include <glm/glm.hpp>

#include <fstream>
#include <stdexcept>
#include <string>

namespace rad::test {

std::vector<IlluminancePoint> workPlanePoints(const std::vector<Polygon>& polygons, double height, int count_s,
                                              int count_t, double margin) {
  const Polygon* floor = nullptr;
  for (const Polygon& p : polygons)
    if (p.normal.y > 0.99 && (!floor || p.area > floor->area)) floor = &p;
  if (!floor) throw std::runtime_error("work plane: the scene has no upward-facing polygon");
  const Frame& f = floor->frame;
  const double inset_s = std::min(0.45, margin / glm::length(f.u));
  const double inset_t = std::min(0.45, margin / glm::length(f.v));
  std::vector<IlluminancePoint> points;
  points.reserve(static_cast<size_t>(count_s * count_t));
  for (int i = 0; i < count_s; ++i)
    for (int j = 0; j < count_t; ++j) {
      const double s = inset_s + (1.0 - 2.0 * inset_s) * (i + 0.5) / count_s;
      const double t = inset_t + (1.0 - 2.0 * inset_t) * (j + 0.5) / count_t;
      points.push_back({f.point(s, t) + Vec3(0.0, height, 0.0), Vec3(0.0, 1.0, 0.0)});
    }
  return points;
}

std::vector<IlluminancePoint> workPlanePoints(const std::filesystem::path& scene, double height, int count_s,
                                              int count_t, double margin) {
  const Scene s = loadGltf(scene);
  return workPlanePoints(mergeCoplanarTriangles(s), height, count_s, count_t, margin);
}

std::vector<double> readLuxColumn(const std::filesystem::path& illuminance_csv) {
  std::ifstream in(illuminance_csv);
  std::string line;
  std::getline(in, line);
  std::vector<double> lux;
  while (std::getline(in, line)) lux.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  return lux;
}

}  // namespace rad::test
