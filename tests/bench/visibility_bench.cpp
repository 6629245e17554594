// Shadow queries of the classroom (Shirley's ERW5 test scene 8), or of the glTF scene named by
// RADIOSITY_BENCH_SCENE (tests/bench/scaling: the raw Embree rate on its building), answered by
// each visibility component: queries per second on one thread, the grid's share for hybrid, and
// the mismatch rate against Embree. Numbers are printed, not asserted.
#include "engine/scene/gltf_import.h"
#include "engine/scene/polygon.h"
#include "engine/visibility/embree_scene.h"
#include "engine/visibility/visibility.h"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <vector>

namespace {

using rad::Vec3;

struct Segment {
  Vec3 a, b;
};

struct Classroom {
  rad::Scene scene;
  std::vector<rad::Polygon> polygons;
  std::vector<Segment> segments;
  std::vector<bool> embree_answers;
};

// Pairs of points on surfaces that face each other, area-weighted and pushed epsilon off their
// fronts (the solver's quadrature-pair queries), and points towards the lights.
std::vector<Segment> shadowQueries(const rad::Scene& scene, const std::vector<rad::Polygon>& polygons,
                                   double epsilon, size_t n) {
  std::vector<uint32_t> tri_polygon;
  std::vector<double> areas;
  for (uint32_t p = 0; p < polygons.size(); ++p)
    for (const uint32_t t : polygons[p].triangles) {
      const auto& v = scene.triangles[t].p;
      tri_polygon.push_back(p);
      areas.push_back(0.5 * glm::length(glm::cross(v[1] - v[0], v[2] - v[0])));
    }
  std::vector<uint32_t> tri_index;
  for (const auto& p : polygons) tri_index.insert(tri_index.end(), p.triangles.begin(), p.triangles.end());
  std::mt19937_64 rng(11);
  std::discrete_distribution<size_t> pick(areas.begin(), areas.end());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto sample = [&](Vec3& normal) {
    const size_t i = pick(rng);
    const auto& v = scene.triangles[tri_index[i]].p;
    double s = u(rng), t = u(rng);
    if (s + t > 1.0) s = 1.0 - s, t = 1.0 - t;
    normal = polygons[tri_polygon[i]].normal;
    return v[0] + s * (v[1] - v[0]) + t * (v[2] - v[0]) + epsilon * normal;
  };
  std::vector<Segment> out;
  while (out.size() < n) {
    Vec3 na, nb;
    const Vec3 a = sample(na), b = sample(nb);
    if (glm::dot(na, b - a) > 1e-3 && glm::dot(nb, a - b) > 1e-3) out.push_back({a, b});
    for (const auto& light : scene.lights)
      if (out.size() < n && light.type != rad::LightType::directional) out.push_back({a, light.position});
  }
  return out;
}

const Classroom& classroom() {
  static const Classroom c = [] {
    Classroom c;
    const char* chosen = std::getenv("RADIOSITY_BENCH_SCENE");
    c.scene = rad::loadGltf(chosen != nullptr && *chosen != '\0'
                                ? std::filesystem::path(chosen)
                                : std::filesystem::path(RADIOSITY_TEST_DATA) / "scenes/classroom.glb");
    c.polygons = rad::mergeCoplanarTriangles(c.scene);
    const rad::EmbreeScene embree(c.scene, c.polygons);
    c.segments = shadowQueries(c.scene, c.polygons, embree.epsilon(), 200000);
    for (const auto& s : c.segments) c.embree_answers.push_back(embree.occluded(s.a, s.b));
    return c;
  }();
  return c;
}

// range(0): component (0 embree, 1 voxel, 2 hybrid); range(1): cells along the scene diagonal
// (0: the default voxel size).
void BM_ShadowQueries(benchmark::State& state) {
  const Classroom& c = classroom();
  const auto kind = static_cast<rad::VisibilityKind>(state.range(0));
  const double h = state.range(1) > 0 ? c.scene.diagonal() / static_cast<double>(state.range(1)) : 0.0;
  const auto vis = rad::makeVisibility(kind, c.scene, c.polygons, h);
  size_t mismatches = 0, queries = 0;
  for (auto _ : state) {
    for (size_t i = 0; i < c.segments.size(); ++i) {
      const bool blocked = vis->occluded(c.segments[i].a, c.segments[i].b);
      mismatches += blocked != c.embree_answers[i] ? 1 : 0;
    }
    queries += c.segments.size();
  }
  const rad::VisibilityReport r = vis->report();
  state.counters["queries_per_s"] = benchmark::Counter(static_cast<double>(queries), benchmark::Counter::kIsRate);
  state.counters["mismatch_rate"] = static_cast<double>(mismatches) / static_cast<double>(queries);
  state.counters["grid_decided"] =
      r.shadow_queries > 0 ? static_cast<double>(r.grid_clear + r.grid_blocked) / static_cast<double>(r.shadow_queries) : 0.0;
  state.counters["voxel_mm"] = 1000.0 * r.voxel_size_m;
  state.counters["active_voxels"] = static_cast<double>(r.active_voxels);
  state.counters["grid_MiB"] = static_cast<double>(r.grid_bytes) / (1024.0 * 1024.0);
  state.SetLabel(r.component);
}

BENCHMARK(BM_ShadowQueries)
    ->ArgsProduct({{0}, {0}})
    ->ArgsProduct({{1, 2}, {0, 64, 128, 512}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
