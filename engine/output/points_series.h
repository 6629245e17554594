#pragma once
// Illuminance at the calculation points from a solution: the bake's illuminance.csv, the
// `illuminance` command's answer, and the series recorded while the solve runs.
#include "engine/mesh/solution.h"
#include "engine/options.h"
#include "engine/output/points_csv.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/visibility/visibility.h"

#include <filesystem>
#include <fstream>
#include <vector>

namespace rad {

// Total illuminance (lux) at each point. Each point's value is the one it has alone (the query
// reads the solution and casts rays, nothing shared is written): the values do not depend on
// the threads.
std::vector<double> illuminanceAt(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& vis,
                                  const Solution& solution, const std::vector<IlluminancePoint>& points,
                                  QueryScope scope = QueryScope::seen);

// Writes `path` as writeIlluminanceCsv does; throws std::runtime_error when it cannot.
void writeIlluminanceFile(const std::filesystem::path& path, const std::vector<IlluminancePoint>& points,
                          const std::vector<double>& lux);

// The illuminance at the calculation points as the solve goes, one row per record: solve time
// (less the time spent here), unshot fraction, then one column per point. The scene, the
// polygons, the visibility and the points must outlive it.
class PointSeries {
 public:
  PointSeries(const std::filesystem::path& path, const std::vector<IlluminancePoint>& points, const Scene& scene,
              const std::vector<Polygon>& polygons, const Visibility& vis);

  // Records when the solve time has reached the next mark (or `last`).
  void offer(const Solution& solution, double t_s, double unshot_fraction, bool last);

 private:
  static constexpr double kGrowth = 1.3;
  static constexpr double kMinStep_s = 0.2;
  std::filesystem::path path_;
  const std::vector<IlluminancePoint>& points_;
  const Scene& scene_;
  const std::vector<Polygon>& polygons_;
  const Visibility& vis_;
  std::ofstream out_;
  double spent_s_ = 0.0;
  double next_s_ = 0.0;
};

}  // namespace rad
