#include "engine/output/points_series.h"

#include "engine/query/point_irradiance.h"

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <stdexcept>

namespace rad {

std::vector<double> illuminanceAt(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& vis,
                                  const Solution& solution, const std::vector<IlluminancePoint>& points,
                                  QueryScope scope) {
  std::vector<IrradianceQuery> queries;
  queries.reserve(points.size());
  for (const IlluminancePoint& point : points) queries.push_back({point.position, glm::normalize(point.normal)});
  const std::vector<Rgb> e = irradianceAtPoints(scene, polygons, solution, vis, queries, true, scope);
  std::vector<double> lux(points.size());
  std::transform(e.begin(), e.end(), lux.begin(), [](const Rgb& c) { return luminance(c); });
  return lux;
}

void writeIlluminanceFile(const std::filesystem::path& path, const std::vector<IlluminancePoint>& points,
                          const std::vector<double>& lux) {
  std::ofstream out(path);
  writeIlluminanceCsv(out, points, lux);
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

PointSeries::PointSeries(const std::filesystem::path& path, const std::vector<IlluminancePoint>& points,
                         const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& vis)
    : path_(path), points_(points), scene_(scene), polygons_(polygons), vis_(vis), out_(path) {
  out_ << "t_s,unshot_fraction";
  for (size_t i = 0; i < points.size(); ++i) out_ << ",p" << i;
  out_ << "\n";
  if (!out_) throw std::runtime_error(path.string() + ": cannot write");
}

void PointSeries::offer(const Solution& solution, double t_s, double unshot_fraction, bool last) {
  const double t = t_s - spent_s_;
  if (!last && t < next_s_) return;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<double> lux = illuminanceAt(scene_, polygons_, vis_, solution, points_);
  out_ << std::setprecision(9) << t << ',' << unshot_fraction;
  for (double e : lux) out_ << ',' << e;
  out_ << "\n" << std::flush;
  if (!out_) throw std::runtime_error(path_.string() + ": cannot write");
  spent_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  next_s_ = std::max(kGrowth * t, t + kMinStep_s);
}

}  // namespace rad
