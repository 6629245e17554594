#include "engine/query/residual.h"

#include "engine/mesh/hierarchy.h"
#include "engine/query/point_irradiance.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace rad {

double estimateResidual(const Scene& scene, const std::vector<Polygon>& polygons,
                        const Solution& solution, const Visibility& vis, size_t samples) {
  // The leaves sampled are every stride-th, counted surface by surface in element order. The
  // hierarchies may be paged out, so the count reads each once and keeps none, and the samples
  // are taken in one more pass and gathered together.
  const auto sampled = [](const Element& e) { return e.isLeaf() && e.coverage > 0.5; };
  std::vector<size_t> first_leaf(solution.surfaces.size() + 1, 0);
  for (uint32_t si = 0; si < solution.surfaces.size(); ++si) {
    const auto h = solution.hierarchy(si);
    first_leaf[si + 1] = first_leaf[si] + size_t(std::count_if(h->elements.begin(), h->elements.end(), sampled));
  }
  const size_t leaves = first_leaf.back();
  if (leaves == 0) return 0.0;
  const size_t stride = std::max<size_t>(1, leaves / samples);
  struct Sample {
    uint32_t surface;
    double area;
    Rgb held, radiosity;
  };
  std::vector<Sample> taken;
  std::vector<IrradianceQuery> queries;
  size_t next = stride / 2;
  for (uint32_t si = 0; si < solution.surfaces.size() && next < leaves; ++si) {
    if (next >= first_leaf[si + 1]) continue;
    const Surface& s = solution.surfaces[si];
    const Frame& f = polygons[s.polygon].frame;
    const auto h = solution.hierarchy(si);
    size_t k = first_leaf[si];
    for (const Element& e : h->elements) {
      if (next >= first_leaf[si + 1]) break;
      if (!sampled(e)) continue;
      if (k++ != next) continue;
      next += stride;
      const double sc = 0.5 * (e.s0 + e.s1), tc = 0.5 * (e.t0 + e.t1);
      taken.push_back({si, elementArea(f, e), h->valueAt(Field::irradiance, sc, tc), e.radiosity});
      queries.push_back({f.point(sc, tc), s.normal});
    }
  }
  const std::vector<Rgb> gathered = irradianceAtPoints(scene, polygons, solution, vis, queries);
  double residual = 0.0, norm = 0.0;
  for (size_t i = 0; i < taken.size(); ++i) {
    const Sample& t = taken[i];
    residual += t.area * std::abs(luminance(solution.surfaces[t.surface].reflectance * (gathered[i] - t.held)));
    norm += t.area * luminance(t.radiosity);
  }
  return norm > 0.0 ? residual / norm : 0.0;
}

}  // namespace rad
