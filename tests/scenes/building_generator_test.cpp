// The generated building: the same bytes from the same seed, the counts it promises, a valid
// glb, sealed rooms that are closed shells, and a bake in which no light leaks into them.
#include "tests/scenes/building_generator.h"

#include "engine/bake.h"
#include "engine/scene/gltf_import.h"
#include "engine/scene/polygon.h"
#include "engine/visibility/embree_scene.h"
#include "tests/engine/gltf_validator.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <numeric>
#include <sstream>

namespace rad {
namespace {

namespace fs = std::filesystem;
using scenes::Building;
using scenes::BuildingSpec;
using scenes::Room;

struct Generated {
  Building building;
  fs::path glb;
};

Generated generate(uint64_t seed, size_t target, const fs::path& dir) {
  BuildingSpec spec;
  spec.seed = seed;
  spec.target_triangles = target;
  Generated g{scenes::planBuilding(spec), dir / ("building_" + std::to_string(seed) + "_" + std::to_string(target) + ".glb")};
  scenes::writeBuildingGlb(g.building, g.glb);
  return g;
}

std::string bytesOf(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Directions spread evenly over the sphere (Fibonacci lattice), none along an axis.
std::vector<Vec3> sphereDirections(int n) {
  std::vector<Vec3> dirs;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double y = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - y * y);
    dirs.emplace_back(r * std::cos(golden * i + 0.1), y, r * std::sin(golden * i + 0.1));
  }
  return dirs;
}

// Möller–Trumbore, independent of Embree: distance along d to the triangle, or none.
std::optional<double> hitDistance(const Vec3& o, const Vec3& d, const Triangle& t) {
  const Vec3 e1 = t.p[1] - t.p[0], e2 = t.p[2] - t.p[0], q = glm::cross(d, e2);
  const double det = glm::dot(e1, q);
  if (std::abs(det) < 1e-14) return std::nullopt;
  const Vec3 s = o - t.p[0];
  const double u = glm::dot(s, q) / det;
  const Vec3 r = glm::cross(s, e1);
  const double v = glm::dot(d, r) / det;
  const double dist = glm::dot(e2, r) / det;
  if (u < 0.0 || v < 0.0 || u + v > 1.0 || dist <= 0.0) return std::nullopt;
  return dist;
}

const std::string& nodeName(const Scene& scene, const Triangle& t) {
  return scene.nodes.at(static_cast<size_t>(scene.primitives.at(t.source).node)).name;
}

bool isShell(const Scene& scene, const Triangle& t) {
  const std::string& m = scene.materials.at(t.material).name;
  return m == "floor" || m == "wall" || m == "ceiling";
}

// Fraction of rays from `origin` that hit a front face among `tris` (the independent test).
double closedFraction(const std::vector<Triangle>& tris, const Vec3& origin) {
  const auto dirs = sphereDirections(2000);
  int closed = 0;
  for (const Vec3& d : dirs) {
    std::optional<double> best;
    const Triangle* nearest = nullptr;
    for (const Triangle& t : tris)
      if (const auto h = hitDistance(origin, d, t); h && (!best || *h < *best)) best = h, nearest = &t;
    closed += nearest != nullptr && glm::dot(nearest->normal(), d) < 0.0;
  }
  return static_cast<double>(closed) / static_cast<double>(dirs.size());
}

// One 10k building shared by the tests that only read it; its folder goes when the tests end.
struct SharedBuilding {
  fs::path dir;
  Generated small;
  ~SharedBuilding() { fs::remove_all(dir); }
};

const SharedBuilding& shared() {
  static const SharedBuilding building = [] {
    const fs::path dir = test::freshTempDir("building_generator");
    return SharedBuilding{dir, generate(7, 10000, dir)};
  }();
  return building;
}

class BuildingGenerator : public ::testing::Test {
 protected:
  const fs::path& dir() const { return shared().dir; }
  const Generated& small() const { return shared().small; }
};

TEST_F(BuildingGenerator, SameSeedSameBytesAnotherSeedDiffers) {
  const fs::path again = dir() / "again";
  const Generated a = generate(7, 10000, again);
  EXPECT_EQ(bytesOf(a.glb), bytesOf(small().glb));
  const Generated b = generate(8, 10000, dir());
  EXPECT_NE(bytesOf(b.glb), bytesOf(small().glb));
}

void expectCounts(const Generated& g, size_t target) {
  const Building& b = g.building;
  const Scene scene = loadGltf(g.glb);
  EXPECT_EQ(scene.triangles.size(), b.triangles);  // none degenerate
  EXPECT_NEAR(static_cast<double>(scene.triangles.size()), static_cast<double>(target), 0.1 * target);

  // Sealed rooms, from the node names the file carries: a tenth of each floor, at least one.
  std::map<std::string, int> sealed_per_floor;
  for (const SceneNode& n : scene.nodes)
    if (n.name.size() > 7 && n.name.ends_with(" sealed")) ++sealed_per_floor[n.name.substr(0, n.name.find(' ', 6))];
  const int per_floor = b.rooms_x * b.rooms_z;
  EXPECT_EQ(sealed_per_floor.size(), static_cast<size_t>(b.floors));
  for (const auto& [floor, count] : sealed_per_floor) EXPECT_EQ(count, std::max(1, per_floor / 10)) << floor;
  EXPECT_EQ(b.sealed_rooms, static_cast<size_t>(b.floors * std::max(1, per_floor / 10)));

  // Two luminaires in every lit room, none in a sealed one, all photometric and aimed down.
  EXPECT_EQ(scene.lights.size(), 2 * (b.rooms.size() - b.sealed_rooms));
  EXPECT_EQ(scene.lights.size(), b.luminaires);
  for (const PunctualLight& l : scene.lights) {
    EXPECT_EQ(l.type, LightType::photometric);
    EXPECT_NEAR(l.direction.y, -1.0, 1e-9);
    const auto room = std::find_if(b.rooms.begin(), b.rooms.end(), [&](const Room& r) {
      const Vec3 local = l.position - r.origin;
      return local.x > 0 && local.x < r.size.x && local.y > 0 && local.y < r.size.y && local.z > 0 && local.z < r.size.z;
    });
    ASSERT_NE(room, b.rooms.end()) << l.name;
    EXPECT_FALSE(room->sealed) << l.name;
    EXPECT_NEAR(l.position.y - room->origin.y, room->size.y - 0.1, 1e-6);
  }
}

TEST_F(BuildingGenerator, CountsAt10kTriangles) { expectCounts(small(), 10000); }

TEST_F(BuildingGenerator, CountsAt100kTriangles) { expectCounts(generate(3, 100000, dir()), 100000); }

TEST_F(BuildingGenerator, TrianglesAreWellShapedAndFurnitureStaysInsideItsRoom) {
  const Scene scene = loadGltf(small().glb);
  std::map<std::string, const Room*> rooms;
  for (const Room& r : small().building.rooms) rooms[r.name()] = &r;
  double worst = 0.0;
  size_t furniture = 0;
  for (const Triangle& t : scene.triangles) {
    const double longest = std::max({glm::length(t.p[1] - t.p[0]), glm::length(t.p[2] - t.p[1]), glm::length(t.p[0] - t.p[2])});
    worst = std::max(worst, longest * longest / (2.0 * t.area()));  // longest edge / its altitude
    if (isShell(scene, t)) continue;
    ++furniture;
    const Room& r = *rooms.at(nodeName(scene, t));
    for (const Vec3& p : t.p) {
      const Vec3 local = p - r.origin;
      EXPECT_TRUE(local.x > 0.05 && local.x < r.size.x - 0.05 && local.z > 0.05 && local.z < r.size.z - 0.05 &&
                  local.y >= -1e-6 && local.y < 1.0)
          << r.name() << " furniture at " << local.x << "," << local.y << "," << local.z;
    }
  }
  EXPECT_GT(furniture, scene.triangles.size() / 2);
  EXPECT_LT(worst, 50.0);
}

TEST_F(BuildingGenerator, TenThousandTriangleGlbPassesTheKhronosValidator) {
  REQUIRE_VALIDATOR();
  test::expectValid(small().glb);
}

TEST_F(BuildingGenerator, SealedRoomsAreClosedShells) {
  const Scene scene = loadGltf(small().glb);
  const std::vector<Polygon> polygons = mergeCoplanarTriangles(scene);
  const EmbreeScene vis(scene, polygons);
  size_t sealed = 0, open = 0;
  for (const Room& r : small().building.rooms) {
    std::vector<Triangle> shell;
    for (const Triangle& t : scene.triangles)
      if (nodeName(scene, t) == r.name() && isShell(scene, t)) shell.push_back(t);
    const Vec3 centre = r.centre(1.5);
    const double fraction = closedFraction(shell, centre);
    if (!r.sealed) {
      // The check can fail: a room with a door or a window lets rays out of its own shell.
      const bool opening = std::any_of(std::begin(r.openings), std::end(r.openings),
                                       [](const auto& o) { return !o.empty(); });
      if (opening) {
        EXPECT_LT(fraction, 1.0) << r.name();
        ++open;
      }
      continue;
    }
    ++sealed;
    EXPECT_EQ(fraction, 1.0) << r.name();
    // In the whole scene too, every first hit is a front face inside the room's box.
    for (const Vec3& d : sphereDirections(500)) {
      const auto hit = vis.intersect(centre, d, 0.0, vis.farDistance());
      ASSERT_TRUE(hit.has_value()) << r.name();
      EXPECT_FALSE(hit->back);
      const Vec3 local = hit->point - r.origin;
      EXPECT_TRUE(local.x > -1e-4 && local.x < r.size.x + 1e-4 && local.y > -1e-4 && local.y < r.size.y + 1e-4 &&
                  local.z > -1e-4 && local.z < r.size.z + 1e-4)
          << r.name() << " ray escaped to " << hit->point.x << "," << hit->point.y << "," << hit->point.z;
    }
  }
  EXPECT_EQ(sealed, small().building.sealed_rooms);
  EXPECT_GT(open, 0u);
}

int runGenerator(const std::string& args) {
  const std::string command = std::string("'") + RADIOSITY_GENERATE_BUILDING + "' " + args + " > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_F(BuildingGenerator, CommandWritesTheGlbAndBothPointFilesAndRefusesBadUsage) {
  const fs::path out = dir() / "cli";
  fs::create_directories(out);
  const std::string glb = (out / "b.glb").string(), points = (out / "p.csv").string();
  EXPECT_EQ(runGenerator("--seed 7 --target-triangles 10000 --out '" + glb + "' --points '" + points + "'"), 0);
  EXPECT_EQ(bytesOf(glb), bytesOf(small().glb));  // the command and the library agree
  const auto lit = readPointsCsv(points);
  const auto sealed = readPointsCsv(out / "p_sealed.csv");
  EXPECT_EQ(sealed.size(), small().building.sealed_rooms);
  EXPECT_EQ(lit.size() + sealed.size(), small().building.rooms.size());
  for (const auto& p : sealed) EXPECT_EQ(p.normal, Vec3(0, 1, 0));
  EXPECT_EQ(runGenerator("--seed x --target-triangles 10000 --out '" + glb + "'"), 2);
  EXPECT_EQ(runGenerator("--seed 1 --out '" + glb + "'"), 2);
  EXPECT_EQ(runGenerator("--seed 1 --target-triangles 10000 --out '" + glb + "' --frobnicate 1"), 2);
  EXPECT_EQ(runGenerator("--seed 1 --target-triangles 10000 --out '" + glb + "' --ies '" + (out / "missing.ies").string() + "'"), 1);
}

// A bake of a small building (four rooms, one sealed). Default options take 333 s on the 10k
// building and 114 s on this one (2-core machine), so the bake is coarse: one pass, 0.25 m
// elements, a looser oracle and fewer link rays (20 s). None of these can let light through a
// wall; they only blur what the lit rooms get.
struct SmallBake {
  Generated g;
  fs::path out;
  BakeSummary summary;
};

SmallBake bakeSmallBuilding(const fs::path& dir) {
  Generated g = generate(11, 1500, dir);
  BakeOptions options;
  options.residual = 0.05;
  options.passes = 1;
  options.min_element_size = 0.25;
  options.oracle_tolerance = 2e-3;
  options.link_rays = 512;
  const BakeSummary summary = bake(g.glb, dir / "bake", options, {});
  return {std::move(g), dir / "bake", summary};
}

// The leak test: the small building read at the work plane. Then points in every room looking
// up, down and at each wall (through its doors and windows): the query that gathers only from
// the surfaces a point's rays reach (and those inside the box of their hits) gives what the
// query over every facing surface gives, each of whose leaves is found hidden or not by its own
// rays. One test, so one bake under ctest.
TEST_F(BuildingGenerator, NoLightReachesSealedRoomsAndPointsSeeWhatTheirRaysReach) {
  const SmallBake b = bakeSmallBuilding(dir() / "small_bake");
  ASSERT_GE(b.g.building.sealed_rooms, 1u);
  EXPECT_TRUE(b.summary.converged);
  {
    const fs::path points = dir() / "small_bake/points.csv";
    scenes::writeCalculationPoints(b.g.building, points);
    const auto lit = readPointsCsv(points);
    const auto dark = readPointsCsv(scenes::sealedPointsPath(points));
    ASSERT_EQ(lit.size() + dark.size(), b.g.building.rooms.size());
    const std::vector<double> lit_lux = illuminanceFromBake(b.out, lit);
    const std::vector<double> dark_lux = illuminanceFromBake(b.out, dark);
    const double mean = std::accumulate(lit_lux.begin(), lit_lux.end(), 0.0) / static_cast<double>(lit_lux.size());
    for (const double e : lit_lux) EXPECT_GT(e, 0.0);
    const double leak = *std::max_element(dark_lux.begin(), dark_lux.end());
    EXPECT_LT(leak, 1e-3 * mean) << "sealed room reads " << leak << " lux against a lit mean of " << mean;
    std::cout << "[ leak ] lit mean " << mean << " lux, sealed max " << leak << " lux, ratio " << leak / mean
              << ", bake " << b.summary.wall_s << " s\n";
  }
  std::vector<IlluminancePoint> points;
  const Vec3 normals[] = {{0, 1, 0}, {0, -1, 0}, {1, 0, 0}, {-1, 0, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const Room& r : b.g.building.rooms)
    for (const double fx : {0.3, 0.7})
      for (const Vec3& n : normals) points.push_back({r.origin + Vec3(fx * r.size.x, 1.2, 0.4 * r.size.z), n});
  const std::vector<double> seen = illuminanceFromBake(b.out, points, QueryScope::seen);
  const std::vector<double> facing = illuminanceFromBake(b.out, points, QueryScope::facing);
  const double mean = std::accumulate(facing.begin(), facing.end(), 0.0) / static_cast<double>(facing.size());
  ASSERT_GT(mean, 0.0);
  // The sealed rooms' points: the leaf-by-leaf query lets up to 4.1e-5 of the mean through
  // (shadow rays to leaves outside slipping past the shells' corners); the point's rays reach
  // only the room's own unlit surfaces: 0.
  const double floor = 1e-4 * mean;
  double worst = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (facing[i] > 1e-3 * mean) worst = std::max(worst, std::abs(seen[i] - facing[i]) / facing[i]);
    EXPECT_NEAR(seen[i], facing[i], 5e-4 * facing[i] + floor)
        << "point " << i << " at (" << points[i].position.x << ", " << points[i].position.y << ", "
        << points[i].position.z << ") facing (" << points[i].normal.x << ", " << points[i].normal.y << ", "
        << points[i].normal.z << ")";
  }
  std::cout << "[ scope ] " << points.size() << " points, mean " << mean
            << " lux, largest relative difference where lit " << worst << "\n";
}

}  // namespace
}  // namespace rad
