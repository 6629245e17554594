// The gathered texels against closed forms: direct light by the inverse-square law, reflected
// light continuous across elements, no light under a wall into a dark room, no seam between
// coplanar charts.
#include "engine/output/atlas.h"
#include "engine/output/exr_pages.h"
#include "engine/output/texel_irradiance.h"

#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solved_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace rad {
namespace {

constexpr double kCandela = 100.0;

// A quick solve: what is checked is how texels read a solution, not how converged it is.
BakeOptions quickSolve() {
  BakeOptions options;
  options.residual = 0.05;
  options.oracle_tolerance = 4.0 * BakeOptions{}.oracle_tolerance;
  return options;
}

// Point light's illuminance on a horizontal surface facing up at x.
double inverseSquareLux(const Vec3& light, const Vec3& x) {
  const Vec3 d = light - x;
  const double r = glm::length(d);
  return kCandela * (d.y / r) / (r * r);
}

// The surface on polygon `polygon`'s front side.
uint32_t frontSurface(const Solution& s, uint32_t polygon) {
  return static_cast<uint32_t>(s.surface_of.at(polygon)[0]);
}

// The polygon whose plane is y = 0 and faces up (the floor).
uint32_t floorPolygon(const std::vector<Polygon>& polygons, double x = -1.0) {
  for (uint32_t i = 0; i < polygons.size(); ++i) {
    const Polygon& p = polygons[i];
    if (p.normal.y > 0.99 && std::abs(p.plane_d) < 1e-9) {
      if (x < 0.0) return i;
      const Vec2 st = p.frame.local(Vec3(x, 0.0, 0.5));
      if (st.x >= 0.0 && st.x <= 1.0 && st.y >= 0.0 && st.y <= 1.0) return i;
    }
  }
  ADD_FAILURE() << "no floor";
  return 0;
}

std::vector<TexelSite> sitesAt(const Frame& frame, const std::vector<Vec3>& points) {
  std::vector<TexelSite> sites;
  for (const Vec3& x : points) sites.push_back(TexelSite{frame.local(x)});
  return sites;
}

// A box [lo, hi] whose six faces look outwards (a wall standing in a room).
void addSolidBox(Scene& scene, const Vec3& lo, const Vec3& hi, uint32_t material) {
  const Vec3 p000(lo.x, lo.y, lo.z), p100(hi.x, lo.y, lo.z), p010(lo.x, hi.y, lo.z), p110(hi.x, hi.y, lo.z),
      p001(lo.x, lo.y, hi.z), p101(hi.x, lo.y, hi.z), p011(lo.x, hi.y, hi.z), p111(hi.x, hi.y, hi.z);
  test::addQuad(scene, p000, p100, p101, p001, material);  // bottom, normal −y
  test::addQuad(scene, p010, p011, p111, p110, material);  // top, +y
  test::addQuad(scene, p000, p010, p110, p100, material);  // z = lo, −z
  test::addQuad(scene, p001, p101, p111, p011, material);  // z = hi, +z
  test::addQuad(scene, p000, p001, p011, p010, material);  // x = lo, −x
  test::addQuad(scene, p100, p110, p111, p101, material);  // x = hi, +x
}

TEST(GatheredTexels, DirectLightIsTheInverseSquareLawWhereElementsAreBlocks) {
  // A black floor under a point light: no reflected light, so the texel is the closed form.
  Scene scene;
  const uint32_t black = test::addMaterial(scene, 0.0);
  test::addQuad(scene, Vec3(0, 0, 0), Vec3(0, 0, 4), Vec3(4, 0, 4), Vec3(4, 0, 0), black);
  const Vec3 light(1.3, 1.0, 2.1);
  scene.lights.push_back(test::pointLight(light, kCandela));
  const auto solved = test::solveScene(scene);
  const Solution& solution = solved->solver->solution();
  const uint32_t floor = floorPolygon(solved->polygons);
  std::vector<Vec3> points;
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 9; ++i) points.emplace_back(0.2 + 0.45 * i, 0.0, 0.13 + 0.46 * j);
  const auto sites = sitesAt(solved->polygons[floor].frame, points);
  const GatheredTexels gathered(solved->scene, solved->polygons, solution, *solved->vis);
  const ElementTexels element(solution);
  const auto g = gathered.evaluate(frontSurface(solution, floor), sites);
  const auto e = element.evaluate(frontSurface(solution, floor), sites);
  double worst_gathered = 0.0, worst_element = 0.0;
  for (size_t k = 0; k < points.size(); ++k) {
    const double exact = inverseSquareLux(light, points[k]);
    worst_gathered = std::max(worst_gathered, std::abs(luminance(g[k]) / exact - 1.0));
    worst_element = std::max(worst_element, std::abs(luminance(e[k]) / exact - 1.0));
  }
  EXPECT_LT(worst_gathered, 1e-3);
  EXPECT_GT(worst_element, 0.01) << "the element values should differ from the closed form (blocks)";
}

// A closed room (reflectance 0.5) lit by a point light: every surface reflects.
std::unique_ptr<test::SolvedScene> litRoom() {
  Scene scene;
  const uint32_t grey = test::addMaterial(scene, 0.5);
  test::addClosedBox(scene, Vec3(0), Vec3(4, 2.5, 3), grey);
  scene.lights.push_back(test::pointLight(Vec3(1.2, 2.0, 1.1), kCandela));
  // Default options: the point query gathers the surfaces' radiosity, unshot light included, so
  // at residual 0.05 it reads above the texels by about that much (median 1.5%).
  return test::solveScene(scene);
}

TEST(GatheredTexels, ReflectedLightIsContinuousAcrossElementsAndAgreesWithThePointQuery) {
  const auto room = litRoom();
  const Solution& solution = room->solver->solution();
  const uint32_t floor = floorPolygon(room->polygons);
  const Vec3 light = room->scene.lights[0].position;
  // A line across the floor, 2 mm apart: the reflected light (texel − closed-form direct) moves by
  // a small share between neighbours, where Haar's elements jump.
  std::vector<Vec3> line;
  for (int i = 0; i < 1500; ++i) line.emplace_back(0.5 + 0.002 * i, 0.0, 2.3);
  const auto sites = sitesAt(room->polygons[floor].frame, line);
  const GatheredTexels gathered(room->scene, room->polygons, solution, *room->vis);
  const auto g = gathered.evaluate(frontSurface(solution, floor), sites);
  const auto e = ElementTexels(solution).evaluate(frontSurface(solution, floor), sites);
  double largest_step = 0.0, largest_element_step = 0.0;
  for (size_t k = 1; k < line.size(); ++k) {
    const double a = luminance(g[k - 1]) - inverseSquareLux(light, line[k - 1]);
    const double b = luminance(g[k]) - inverseSquareLux(light, line[k]);
    largest_step = std::max(largest_step, std::abs(b - a) / std::max(a, b));
    const double ea = luminance(e[k - 1]), eb = luminance(e[k]);
    largest_element_step = std::max(largest_element_step, std::abs(eb - ea) / std::max(ea, eb));
  }
  EXPECT_LT(largest_step, 0.005);
  EXPECT_GT(largest_element_step, 0.01) << "Haar's elements should show as steps on this line";

  // At points over the floor, walls and ceiling, the texels read what the point query reads.
  std::vector<double> differences;
  for (uint32_t p = 0; p < room->polygons.size(); ++p) {
    const Polygon& polygon = room->polygons[p];
    std::vector<Vec3> points;
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) points.push_back(polygon.frame.point(0.1 + 0.2 * i, 0.1 + 0.2 * j));
    const auto values = gathered.evaluate(frontSurface(solution, p), sitesAt(polygon.frame, points));
    for (size_t k = 0; k < points.size(); ++k)
      differences.push_back(std::abs(luminance(values[k]) / room->luxAt(points[k], polygon.normal) - 1.0));
  }
  std::sort(differences.begin(), differences.end());
  const double median = differences[differences.size() / 2];
  const double p90 = differences[differences.size() * 9 / 10];
  EXPECT_LT(median, 0.01);
  EXPECT_LT(p90, 0.03);
  RecordProperty("median_vs_query", std::to_string(median));
  std::printf("texels vs point query over the room: median %.3f%%, p90 %.3f%%, worst %.3f%%\n", 100 * median,
              100 * p90, 100 * differences.back());
}

TEST(GatheredTexels, NoLightUnderAWallIntoTheDarkRoom) {
  // Two rooms on one floor polygon, a 0.2 m wall between them standing on it; the light is in
  // the left room only, so the right room is dark.
  Scene scene;
  const uint32_t grey = test::addMaterial(scene, 0.6);
  test::addClosedBox(scene, Vec3(0), Vec3(4, 2.5, 2), grey);
  addSolidBox(scene, Vec3(1.9, 0.0, 0.0), Vec3(2.1, 2.5, 2.0), grey);
  scene.lights.push_back(test::pointLight(Vec3(1.0, 2.0, 1.0), kCandela));
  const auto solved = test::solveScene(scene, quickSolve());
  const Solution& solution = solved->solver->solution();
  const uint32_t floor = floorPolygon(solved->polygons);
  const Frame& frame = solved->polygons[floor].frame;
  std::vector<Vec3> lit, dark;
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 40; ++i) {
      const Vec3 x(0.005 + 0.0475 * i, 0.0, 0.05 + 0.095 * j);
      lit.push_back(x);
      dark.push_back(Vec3(4.0 - x.x, 0.0, x.z));
    }
  for (const auto& method : {TexelMethod::gathered, TexelMethod::element}) {
    const auto texels = makeTexelIrradiance(method, solved->scene, solved->polygons, solution, *solved->vis);
    const auto lit_values = texels->evaluate(frontSurface(solution, floor), sitesAt(frame, lit));
    const auto dark_values = texels->evaluate(frontSurface(solution, floor), sitesAt(frame, dark));
    double lit_mean = 0.0, dark_max = 0.0;
    for (const Rgb& v : lit_values) lit_mean += luminance(v) / double(lit_values.size());
    for (const Rgb& v : dark_values) dark_max = std::max(dark_max, luminance(v));
    std::printf("%s: lit room's floor %.3f lux, the dark room's brightest floor texel %.3g lux\n",
                method == TexelMethod::gathered ? "gathered" : "element", lit_mean, dark_max);
    if (method == TexelMethod::gathered) {
      EXPECT_LT(dark_max, 1e-3 * lit_mean);
    }
  }
}

// The bilinear lightmap value at frame point st of `surface`, from its chart on `page`.
double lookup(const LightmapImage& page, const Atlas& atlas, uint32_t surface, const Vec2& st) {
  const Vec2 uv = atlas.uv(surface, st.x, st.y);
  const double x = uv.x * page.width - 0.5, y = uv.y * page.height - 0.5;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  const auto at = [&](int xx, int yy) { return luminance(page.at(std::clamp(xx, 0, page.width - 1), std::clamp(yy, 0, page.height - 1))); };
  return (1 - fx) * (1 - fy) * at(x0, y0) + fx * (1 - fy) * at(x0 + 1, y0) + (1 - fx) * fy * at(x0, y0 + 1) +
         fx * fy * at(x0 + 1, y0 + 1);
}

TEST(GatheredTexels, CoplanarChartsMeetWithoutASeam) {
  // One floor of two materials (two polygons, two charts) meeting at x = 2 in a lit room.
  Scene scene;
  const uint32_t grey = test::addMaterial(scene, 0.5), other = test::addMaterial(scene, 0.5);
  const Vec3 lo(0), hi(4, 2.5, 3);
  test::addClosedBox(scene, lo, hi, grey);
  scene.triangles.erase(scene.triangles.begin(), scene.triangles.begin() + 2);  // the floor
  test::addQuad(scene, Vec3(0, 0, 0), Vec3(0, 0, 3), Vec3(2, 0, 3), Vec3(2, 0, 0), grey);
  test::addQuad(scene, Vec3(2, 0, 0), Vec3(2, 0, 3), Vec3(4, 0, 3), Vec3(4, 0, 0), other);
  scene.primitives[0].triangle_count = static_cast<uint32_t>(scene.triangles.size());
  scene.input_triangles = scene.triangles.size();
  scene.lights.push_back(test::pointLight(Vec3(2.3, 2.0, 1.4), kCandela));
  const auto solved = test::solveScene(scene, quickSolve());
  const Solution& solution = solved->solver->solution();
  BakeOptions options;
  options.texel_size = 0.02;
  const Atlas atlas = Atlas::build(solved->polygons, solution, options);
  const GatheredTexels gathered(solved->scene, solved->polygons, solution, *solved->vis);
  const auto pages = renderLightmapPages(solved->polygons, solution, atlas, gathered);
  const uint32_t left = floorPolygon(solved->polygons, 1.0), right = floorPolygon(solved->polygons, 3.0);
  ASSERT_NE(left, right);
  const uint32_t ls = frontSurface(solution, left), rs = frontSurface(solution, right);
  std::vector<double> jumps;
  for (int k = 0; k < 200; ++k) {
    const Vec3 x(2.0, 0.0, 0.05 + 2.9 * (k + 0.5) / 200);
    const double a = lookup(pages.at(atlas.chart(ls).page), atlas, ls, solved->polygons[left].frame.local(x));
    const double b = lookup(pages.at(atlas.chart(rs).page), atlas, rs, solved->polygons[right].frame.local(x));
    jumps.push_back(std::abs(a - b) / std::max(a, b));
  }
  std::sort(jumps.begin(), jumps.end());
  const double median = jumps[jumps.size() / 2], p95 = jumps[jumps.size() * 95 / 100];
  std::printf("seam at x = 2: median jump %.3f%%, 95th percentile %.3f%%\n", 100 * median, 100 * p95);
  EXPECT_LT(median, 0.005);
  EXPECT_LT(p95, 0.02);
}

}  // namespace
}  // namespace rad
