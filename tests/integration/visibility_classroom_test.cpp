// The classroom baked with each visibility component, read at 200 work-plane points: hybrid's
// answers are Embree's, so its illuminance must match; voxel's error is printed and reported.
#include "engine/bake.h"
#include "engine/scene/gltf_import.h"
#include "engine/scene/polygon.h"
#include "tests/scenes/work_plane.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

namespace rad {
namespace {

// A 20 × 10 grid over the floor's interior (its bounding box less 10% on each side), 0.8 m above
// it, facing up. The floor: the upward-facing polygons at the scene's lowest height.
std::vector<IlluminancePoint> workPlanePoints(const std::filesystem::path& scene_file) {
  const Scene scene = loadGltf(scene_file);
  const auto polygons = mergeCoplanarTriangles(scene);
  double floor_y = std::numeric_limits<double>::infinity();
  for (const auto& p : polygons)
    if (p.normal.y > 0.999) floor_y = std::min(floor_y, p.plane_d / p.normal.y);
  Vec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const auto& p : polygons) {
    if (!(p.normal.y > 0.999) || std::abs(p.plane_d / p.normal.y - floor_y) > 1e-3) continue;
    for (const uint32_t t : p.triangles)
      for (const auto& v : scene.triangles[t].p) {
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
      }
  }
  const Vec3 margin = 0.1 * (hi - lo);
  lo += margin;
  hi -= margin;
  std::vector<IlluminancePoint> points;
  const int nx = 20, nz = 10;
  for (int i = 0; i < nx; ++i)
    for (int k = 0; k < nz; ++k)
      points.push_back({{lo.x + (i + 0.5) / nx * (hi.x - lo.x), floor_y + 0.8, lo.z + (k + 0.5) / nz * (hi.z - lo.z)},
                        {0.0, 1.0, 0.0}});
  return points;
}

struct Difference {
  double mean_relative = 0.0;  // |mean(E) − mean(E_ref)| / mean(E_ref)
  double max_relative = 0.0;   // over the points where E_ref is at least 1% of its mean
};

Difference compare(const std::vector<double>& e, const std::vector<double>& ref) {
  double sum = 0.0, sum_ref = 0.0;
  for (size_t i = 0; i < ref.size(); ++i) sum += e[i], sum_ref += ref[i];
  const double mean_ref = sum_ref / static_cast<double>(ref.size());
  Difference d;
  d.mean_relative = std::abs(sum - sum_ref) / sum_ref;
  for (size_t i = 0; i < ref.size(); ++i)
    if (ref[i] >= 0.01 * mean_ref) d.max_relative = std::max(d.max_relative, std::abs(e[i] - ref[i]) / ref[i]);
  return d;
}

struct ComponentBake {
  std::vector<double> lux;
  nlohmann::json report;
};

ComponentBake bakeWith(VisibilityKind kind, const std::string& name, const std::vector<IlluminancePoint>& points) {
  const auto scene = test::testData() / "scenes/classroom.glb";
  const auto out = test::freshTempDir("visibility-classroom-" + name);
  BakeOptions options;
  options.visibility = kind;
  // The components are compared with each other, not with a converged answer: a loose residual
  // and oracle (five times the default tolerance) keep the three bakes to about a minute.
  options.residual = 0.05;
  options.oracle_tolerance = 1e-3;
  bake(scene, out, options, points);
  ComponentBake b;
  b.lux = test::readLuxColumn(out / "illuminance.csv");
  std::ifstream in(out / "report.json");
  in >> b.report;
  std::filesystem::remove_all(out);
  return b;
}

TEST(VisibilityClassroom, HybridMatchesEmbreeAtTheWorkPlane) {
  const auto points = workPlanePoints(test::testData() / "scenes/classroom.glb");
  ASSERT_EQ(points.size(), 200u);
  const ComponentBake embree = bakeWith(VisibilityKind::embree, "embree", points);
  const ComponentBake hybrid = bakeWith(VisibilityKind::hybrid, "hybrid", points);
  const ComponentBake voxel = bakeWith(VisibilityKind::voxel, "voxel", points);
  ASSERT_EQ(embree.lux.size(), points.size());
  ASSERT_EQ(hybrid.lux.size(), points.size());
  ASSERT_EQ(voxel.lux.size(), points.size());
  double mean = 0.0;
  for (const double e : embree.lux) mean += e / static_cast<double>(points.size());
  ASSERT_GT(mean, 0.0);

  const Difference h = compare(hybrid.lux, embree.lux);
  const Difference v = compare(voxel.lux, embree.lux);
  const auto& hv = hybrid.report["plan"]["chosen"]["visibility"];
  std::printf("classroom work plane, mean E %.2f lx (embree)\n", mean);
  std::printf("hybrid: mean %.4f%%, max per point %.4f%%; grid decided %s clear, %s blocked, embree %s\n",
              100.0 * h.mean_relative, 100.0 * h.max_relative, hv["grid_decided"]["clear"].dump().c_str(),
              hv["grid_decided"]["blocked"].dump().c_str(), hv["embree_decided"].dump().c_str());
  std::printf("voxel: mean %.2f%%, max per point %.2f%%\n", 100.0 * v.mean_relative, 100.0 * v.max_relative);
  EXPECT_LT(h.mean_relative, 0.01);
  EXPECT_LT(h.max_relative, 0.01);
  EXPECT_GT(hv["grid_decided"]["clear"].get<uint64_t>() + hv["grid_decided"]["blocked"].get<uint64_t>(), 0u);

  // The report names the component and its grid, and says when no grid was built.
  EXPECT_EQ(embree.report["plan"]["chosen"]["visibility"]["component"], "embree");
  const auto& left_out = embree.report["plan"]["left_out"];
  EXPECT_TRUE(std::any_of(left_out.begin(), left_out.end(), [](const auto& e) { return e["what"] == "voxel grid"; }));
  EXPECT_EQ(hv["component"], "hybrid");
  EXPECT_GT(hv["grid"]["active_voxels"].get<uint64_t>(), 0u);
  EXPECT_GT(hv["grid"]["voxel_size_m"].get<double>(), 0.0);
  EXPECT_EQ(voxel.report["plan"]["chosen"]["visibility"]["component"], "voxel");
  // Voxel's answers are approximate, but never light from nothing or non-finite values.
  for (const double e : voxel.lux) EXPECT_TRUE(std::isfinite(e) && e >= 0.0);
  EXPECT_LE(voxel.report["result"]["max_power_created_lm"].get<double>(), 0.0);
}

}  // namespace
}  // namespace rad
