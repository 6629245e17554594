// The shooting solve with its hierarchies paged out to the SQLite element store: the answer of
// the solve that keeps them all in memory, bit for bit, with a working set that stayed below
// the whole mesh; and a resumed solve reads every hierarchy back from the store. The scene is
// four closed rooms, each lit by its own lamp, so a shot needs one room's surfaces only.
#include "engine/scene/gltf_import.h"
#include "engine/mesh/hierarchy_pager.h"
#include "engine/solver/shooting_solver.h"
#include "storage/sqlite_store.h"
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solved_scene.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

namespace rad {
namespace {

struct PagedSolve {
  Scene scene;
  std::vector<Polygon> polygons;
  std::unique_ptr<Visibility> vis;
  std::unique_ptr<storage::SqliteStore> store;
  std::unique_ptr<ShootingSolver> solver;
  SolveStats stats;
};

Scene fourRooms() {
  Scene scene;
  const uint32_t wall = test::addMaterial(scene, 0.7);
  for (int room = 0; room < 4; ++room) {
    const double x = 3.5 * room;
    test::addClosedBox(scene, {x, 0.0, 0.0}, {x + 3.0, 2.5, 4.0}, wall);
    scene.lights.push_back(test::pointLight({x + 1.0 + 0.25 * room, 2.2, 1.5}, 100.0));
  }
  return scene;
}

std::unique_ptr<PagedSolve> pagedSolve(const std::filesystem::path& file, const BakeOptions& options) {
  auto s = std::make_unique<PagedSolve>();
  s->scene = fourRooms();
  s->polygons = mergeCoplanarTriangles(s->scene, {});
  s->vis = makeVisibility(options.visibility, s->scene, s->polygons, options.voxel_size);
  s->store = std::make_unique<storage::SqliteStore>(file);
  s->solver = std::make_unique<ShootingSolver>(s->scene, s->polygons, *s->vis, *s->store, options);
  s->stats = s->solver->solve();
  return s;
}

BakeOptions roomOptions(BasisKind basis) {
  BakeOptions o;
  o.residual = 0.01;
  o.passes = 2;
  o.oracle_tolerance = 4e-3;
  o.basis = basis;
  return o;
}

void expectSameHierarchies(const Solution& a, const Solution& b) {
  ASSERT_EQ(a.hierarchies.size(), b.hierarchies.size());
  for (uint32_t s = 0; s < a.hierarchies.size(); ++s) {
    const auto ha = a.hierarchy(s), hb = b.hierarchy(s);
    const auto& ea = ha->elements;
    const auto& eb = hb->elements;
    ASSERT_EQ(ea.size(), eb.size()) << "surface " << s;
    for (size_t i = 0; i < ea.size(); ++i) {
      ASSERT_EQ(ea[i].irradiance, eb[i].irradiance) << "surface " << s << " element " << i;
      ASSERT_EQ(ea[i].radiosity, eb[i].radiosity) << "surface " << s << " element " << i;
      ASSERT_EQ(ea[i].first_child, eb[i].first_child) << "surface " << s << " element " << i;
    }
    ASSERT_EQ(ha->higher, hb->higher) << "surface " << s;
  }
}

class HierarchyPagerBasis : public ::testing::TestWithParam<BasisKind> {};

TEST_P(HierarchyPagerBasis, APagedSolveGivesTheUnpagedAnswerBitForBit) {
  const auto whole = test::solveScene(fourRooms(), roomOptions(GetParam()));
  const size_t mesh_bytes = whole->solver->meshBytes();

  BakeOptions paged_options = roomOptions(GetParam());
  paged_options.mesh_cache_mib = double(mesh_bytes) / 8.0 / 1048576.0;  // an eighth of the mesh
  paged_options.locality_window = 0.0;  // the unpaged solve's shooting order
  const auto dir = test::freshTempDir(std::string("hierarchy_pager_") + basisName(GetParam()));
  const auto paged = pagedSolve(dir / "store.sqlite", paged_options);

  EXPECT_EQ(paged->stats.shots, whole->stats.shots);
  EXPECT_EQ(paged->stats.passes, whole->stats.passes);
  expectSameHierarchies(paged->solver->solution(), whole->solver->solution());

  const PagerCounters& c = paged->solver->pagerCounters();
  EXPECT_GT(c.misses, 0u);
  EXPECT_GT(c.hits, 0u);
  EXPECT_GT(c.evictions, 0u);
  EXPECT_GT(c.puts, 0u);
  // The working set stayed below the mesh the unpaged solve held.
  EXPECT_LT(c.peak_resident_bytes, mesh_bytes);
  EXPECT_EQ(paged->solver->meshBytes(), mesh_bytes);

  // The outputs read the solution through a cache of the same size: none of it stays in
  // memory past the solve, and the cache held at most its limit, or one hierarchy larger than
  // it: what it kept is dropped before a read, not only after it.
  size_t largest = 0;
  for (uint32_t s = 0; s < paged->solver->solution().surfaces.size(); ++s) {
    EXPECT_FALSE(paged->solver->solution().inMemory(s)) << "surface " << s;
    largest = std::max(largest, hierarchyBytes(*whole->solver->solution().hierarchy(s)));
  }
  const OutputCacheCounters reads = paged->solver->outputCacheCounters();
  EXPECT_GT(reads.misses, 0u);
  EXPECT_LE(reads.peak_bytes, std::max(paged_options.meshCacheBytes(), largest));
  EXPECT_EQ(paged->solver->solution().leafCount(0), whole->solver->solution().leafCount(0));
  EXPECT_EQ(paged->solver->solution().meanRadiosity(5), whole->solver->solution().meanRadiosity(5));

  // A resumed solve of the finished bake reads every hierarchy back, paged, and has the answer.
  paged_options.resume = true;
  ShootingSolver resumed(paged->scene, paged->polygons, *paged->vis, *paged->store, paged_options);
  ASSERT_TRUE(resumed.hasCheckpoint());
  resumed.solve();
  expectSameHierarchies(resumed.solution(), whole->solver->solution());
  EXPECT_NO_THROW(paged->store->verify());

  // The ordered shooter: another order, the same light within the solver's tolerance, fewer
  // hierarchies read back.
  BakeOptions local_options = paged_options;
  local_options.resume = false;
  local_options.locality_window = 0.1;
  const auto local = pagedSolve(dir / "local.sqlite", local_options);
  EXPECT_NEAR(test::meanLeafLux(local->solver->solution(), local->polygons) /
                  test::meanLeafLux(whole->solver->solution(), whole->polygons), 1.0, 0.01);
  EXPECT_LT(local->solver->pagerCounters().misses, c.misses);
}

// A cache that holds less than one shot's receivers: the shot takes them in blocks that fit it,
// each put out to the store once lit (the direct pass and the resets likewise), so the working
// set stays within the limit and two hierarchies (the shooter, a receiver that grew past the
// limit); the answer is the same bit for bit.
TEST_P(HierarchyPagerBasis, AShotThatSeesMoreThanTheCacheTakesItsReceiversInBlocks) {
  const auto whole = test::solveScene(fourRooms(), roomOptions(GetParam()));
  const Solution& reference = whole->solver->solution();
  size_t largest = 0;
  for (uint32_t s = 0; s < reference.surfaces.size(); ++s)
    largest = std::max(largest, hierarchyBytes(*reference.hierarchy(s)));

  BakeOptions paged_options = roomOptions(GetParam());
  // A room's six surfaces take several times this: every shot is cut into blocks.
  paged_options.mesh_cache_mib = double(largest) / 1048576.0;
  paged_options.locality_window = 0.0;
  const auto dir = test::freshTempDir(std::string("hierarchy_pager_blocks_") + basisName(GetParam()));
  const auto paged = pagedSolve(dir / "store.sqlite", paged_options);

  EXPECT_EQ(paged->stats.shots, whole->stats.shots);
  expectSameHierarchies(paged->solver->solution(), reference);
  const PagerCounters& c = paged->solver->pagerCounters();
  EXPECT_LE(c.peak_resident_bytes, paged_options.meshCacheBytes() + 2 * largest)
      << "the limit " << paged_options.meshCacheBytes() << ", the largest hierarchy " << largest;
}

INSTANTIATE_TEST_SUITE_P(Bases, HierarchyPagerBasis, ::testing::Values(BasisKind::haar, BasisKind::linear),
                         [](const auto& info) { return std::string(basisName(info.param)); });

TEST(HierarchyPager, AMissingRecordNamesTheSurface) {
  const auto dir = test::freshTempDir("hierarchy_pager_missing");
  const storage::SqliteStore store(dir / "store.sqlite");
  try {
    readStoredHierarchy(store, 7, BasisKind::haar);
    FAIL() << "an absent record was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("surface 7"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rad
