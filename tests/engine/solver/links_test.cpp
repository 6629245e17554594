// LinkSet and KeptLinks: which surfaces a surface's cosine-distributed rays find (a share of
// them equal to the form factor), when it is enclosed (every ray lands on a receiving side),
// the mutual links that give a thin strip's neighbour the strip back, and the kept refined
// interactions' memory.
#include "engine/solver/links.h"

#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solver/solver_mesh_fixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace rad {
namespace {

using test::addMaterial;
using test::addQuad;

bool contains(const std::vector<uint32_t>& v, uint32_t x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// Two unit squares facing each other 1 m apart (Howell C-11: F = 0.19982 each way).
Scene facingSquares() {
  Scene scene;
  addQuad(scene, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, addMaterial(scene, 0.5));  // facing −z
  addQuad(scene, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, addMaterial(scene, 0.5));  // facing +z
  return scene;
}

TEST(LinkSet, FacingSquaresFindEachOtherAndNotThemselves) {
  auto m = test::meshScene(facingSquares());
  ASSERT_EQ(m->mesh->solution.surfaces.size(), 2u);
  LinkSet links(*m->mesh);
  EXPECT_EQ(links.of(0), std::vector<uint32_t>{1});
  EXPECT_EQ(links.of(1), std::vector<uint32_t>{0});
  EXPECT_TRUE(links.known(0) && links.known(1));
  EXPECT_EQ(links.total(), 2u);
  // Most of each square's light leaves the pair.
  EXPECT_FALSE(links.enclosed(0));
  EXPECT_FALSE(links.enclosed(1));
  // The rays are cosine-distributed from points spread over the square: the share that hits
  // the other square is its form factor.
  const DiscoveredLinks found = links.discover(0);
  ASSERT_EQ(found.receivers, std::vector<uint32_t>{1});
  ASSERT_EQ(found.hits.size(), 1u);
  EXPECT_EQ(found.rays, static_cast<uint32_t>(BakeOptions{}.link_rays));
  EXPECT_NEAR(static_cast<double>(found.hits[0]) / found.rays / 0.19982, 1.0, 0.03);
  EXPECT_FALSE(found.enclosed);
  // A second set over the same store reads the lists found (and their enclosure) back.
  LinkSet again(*m->mesh);
  EXPECT_EQ(again.of(1), std::vector<uint32_t>{0});
  EXPECT_FALSE(again.enclosed(1));
}

// A shooter's link rays grow with the flux it shoots: a receiver that would take a tenth of the
// oracle's tolerance from it (form factor f = 0.1 ε P0 / Φ) gets 3 expected hits. A fixed count
// leaves a luminaire's many small receivers (each under the tolerance, together 6% of its light
// in a classroom) unfound; a dim shooter keeps the option's count.
TEST(LinkRays, EnoughForAReceiverOfATenthOfTheTolerance) {
  BakeOptions o;
  o.oracle_tolerance = 2e-4;
  o.link_rays = 2048;
  // A luminaire shooting a quarter of the classroom's 26,993 lm: f = 0.1 × 2e-4 × 26,993 / 6,748
  // = 8.0e-5, n = 3 / f = 37,500.
  EXPECT_NEAR(linkRays(o, 6748.0, 26993.0), 37500.0, 10.0);
  // With the probability of finding such a receiver, 1 − (1 − f)^n, at least 95%.
  const double f = 0.1 * o.oracle_tolerance * 26993.0 / 6748.0;
  EXPECT_GT(1.0 - std::pow(1.0 - f, linkRays(o, 6748.0, 26993.0)), 0.95);
  EXPECT_EQ(linkRays(o, 10.0, 26993.0), 2048) << "a dim shooter: the option's count";
  EXPECT_EQ(linkRays(o, 0.0, 26993.0), 2048);
  EXPECT_EQ(linkRays(o, 1e6, 1.0), 1 << 18) << "capped";
  o.link_rays = 100'000;
  EXPECT_EQ(linkRays(o, 6748.0, 26993.0), 100'000) << "never fewer than asked for";
}

// Each face of a closed box sees the other five and every ray lands on one of them; without
// its ceiling, none of the rest is enclosed.
void expectBox(bool closed, double mutual_link_share) {
  Scene scene;
  test::addClosedBox(scene, {0, 0, 0}, {2, 1, 1.5}, addMaterial(scene, 0.5));
  if (!closed) {  // drop the ceiling (the second quad addClosedBox adds)
    scene.triangles.erase(scene.triangles.begin() + 2, scene.triangles.begin() + 4);
    scene.primitives[0].triangle_count = static_cast<uint32_t>(scene.triangles.size());
    scene.input_triangles = scene.triangles.size();
  }
  BakeOptions options;
  options.mutual_link_share = mutual_link_share;
  auto m = test::meshScene(std::move(scene), options);
  const uint32_t n = static_cast<uint32_t>(m->mesh->solution.surfaces.size());
  ASSERT_EQ(n, closed ? 6u : 5u);
  LinkSet links(*m->mesh);
  size_t total = 0;
  for (uint32_t s = 0; s < n; ++s) {
    const std::vector<uint32_t> of = links.of(s);
    EXPECT_FALSE(contains(of, s)) << "surface " << s << " links to itself";
    // Every other face (the walls of the open box see each other and the floor; the floor
    // sees the four walls).
    EXPECT_EQ(of.size(), n - 1) << "surface " << s;
    EXPECT_TRUE(std::is_sorted(of.begin(), of.end()));
    EXPECT_EQ(links.enclosed(s), closed) << "surface " << s;
    total += of.size();
  }
  EXPECT_EQ(links.total(), total);
}

TEST(LinkSet, EveryFaceOfAClosedBoxIsEnclosed) { expectBox(true, 0.0); }
TEST(LinkSet, NoFaceOfAnOpenBoxIsEnclosed) { expectBox(false, 0.0); }
// Found all at once and made mutual (findMutual): the same lists and the same enclosure.
TEST(LinkSet, MutualLinksKeepTheBoxEnclosed) {
  expectBox(true, 0.01);
  expectBox(false, 0.01);
}

// A strip 0.1 mm × 1 m facing a 4 m × 3 m wall 1 m away, across from its middle. The strip's
// rays find the wall with the strip's form factor to it, about 0.78; the wall's find the strip
// with the wall's, (A_strip / A_wall) F_strip→wall ≈ 7e-6 a ray: none of its 2048 does. With mutual_link_share at 0
// (the default: "a surface shoots to what its own link rays hit") the wall's list has no strip;
// above 0, the strip's rays that hit the wall give the wall the strip, when they are at least
// that share of its rays.
struct StripBesideWall {
  std::unique_ptr<test::MeshScene> m;
  uint32_t wall = 0, strip = 0;
};

StripBesideWall stripBesideWall(double mutual_link_share) {
  Scene scene;
  const uint32_t wall_m = addMaterial(scene, 0.5), strip_m = addMaterial(scene, 0.5);
  addQuad(scene, {0, 0, 0}, {0, 3, 0}, {0, 3, 4}, {0, 0, 4}, wall_m);  // x = 0, facing +x
  const double w = 1e-4;
  addQuad(scene, {1, 1.5, 1.5}, {1, 1.5, 2.5}, {1, 1.5 + w, 2.5}, {1, 1.5 + w, 1.5}, strip_m);  // x = 1, facing −x
  BakeOptions options;
  options.mutual_link_share = mutual_link_share;
  StripBesideWall s;
  s.m = test::meshScene(std::move(scene), options);
  s.wall = s.m->surfaceOf(wall_m);
  s.strip = s.m->surfaceOf(strip_m);
  EXPECT_NEAR(s.m->polygons[s.m->mesh->solution.surfaces[s.strip].polygon].normal.x, -1.0, 1e-9);
  return s;
}

TEST(LinkSet, WallGetsAThinStripOnlyThroughMutualLinks) {
  {
    auto s = stripBesideWall(BakeOptions{}.mutual_link_share);
    ASSERT_EQ(BakeOptions{}.mutual_link_share, 0.0);  // as options.h documents
    LinkSet links(*s.m->mesh);
    // What the default does: the strip sees the wall, the wall's own rays miss the strip.
    EXPECT_EQ(links.of(s.strip), std::vector<uint32_t>{s.wall});
    EXPECT_TRUE(links.discover(s.wall).receivers.empty());
    EXPECT_TRUE(links.of(s.wall).empty());
    const DiscoveredLinks strip_rays = links.discover(s.strip);
    ASSERT_EQ(strip_rays.hits.size(), 1u);
    // F_strip→wall: the strip is thin, so nearly a line of points facing the wall, each seeing
    // it as four corner rectangles (Howell B-3): 1.5 m up and down, z and 4 − z across (0.780
    // at the centre, 0.768 at the ends), averaged along the strip.
    double f = 0.0;
    for (int i = 0; i < 100; ++i) {
      const double z = 1.5 + (i + 0.5) / 100.0;
      f += (2.0 * test::cornerFormFactor(1.5, z, 1.0) + 2.0 * test::cornerFormFactor(1.5, 4.0 - z, 1.0)) / 100.0;
    }
    EXPECT_NEAR(static_cast<double>(strip_rays.hits[0]) / strip_rays.rays / f, 1.0, 0.03);
  }
  {
    auto s = stripBesideWall(0.01);
    LinkSet links(*s.m->mesh);
    EXPECT_EQ(links.of(s.wall), std::vector<uint32_t>{s.strip});
    EXPECT_EQ(links.of(s.strip), std::vector<uint32_t>{s.wall});
  }
  {
    // A share no finite wall reaches: the strip's rays that hit the wall are fewer than 99%.
    auto s = stripBesideWall(0.99);
    LinkSet links(*s.m->mesh);
    EXPECT_TRUE(links.of(s.wall).empty());
    EXPECT_EQ(links.of(s.strip), std::vector<uint32_t>{s.wall});
  }
}

TEST(KeptLinks, KeepsWhatReachedSomethingAndCountsItsBytesInTheMesh) {
  auto m = test::meshScene(facingSquares());
  SolverMesh& mesh = *m->mesh;
  const size_t bytes_before = mesh.meshBytes();
  KeptLinks kept(mesh);
  EXPECT_FALSE(kept.known(0));
  EXPECT_EQ(mesh.kept_link_bytes, 0u);
  SolveStats stats;
  std::vector<ReceiverLinks> links(3);
  links[0].receiver = 1;
  links[0].links = {{0, 0, 0.1}, {1, 0, 0.2}};
  links[1].receiver = 1;  // reached nothing
  links[2].receiver = 1;
  links[2].links = {{0, 0, 0.3}, {2, 0, 0.4}, {3, 0, 0.5}};
  kept.keep(0, links, stats);
  ASSERT_TRUE(kept.known(0));
  EXPECT_FALSE(kept.known(1));
  ASSERT_EQ(kept.of(0).size(), 2u);  // the empty receiver dropped
  EXPECT_EQ(kept.of(0)[0].links.size(), 2u);
  EXPECT_EQ(kept.of(0)[1].links.size(), 3u);
  EXPECT_EQ(kept.of(0)[1].links[2].kernel, 0.5);
  // Two receivers' records and five links, held without spare capacity.
  const size_t first = 2 * sizeof(ReceiverLinks) + 5 * sizeof(StoredLink);
  EXPECT_EQ(mesh.kept_link_bytes, first);
  EXPECT_EQ(mesh.meshBytes(), bytes_before + first);
  EXPECT_EQ(stats.stored_links, 5u);
  EXPECT_EQ(stats.stored_link_bytes, first);
  // A shooter whose links reached nothing: known, and nothing held.
  kept.keep(1, std::vector<ReceiverLinks>(2), stats);
  EXPECT_TRUE(kept.known(1));
  EXPECT_TRUE(kept.of(1).empty());
  EXPECT_EQ(mesh.kept_link_bytes, first);
  EXPECT_EQ(stats.stored_links, 5u);
  // A new pass starts them again.
  kept.clear();
  EXPECT_EQ(mesh.kept_link_bytes, 0u);
  EXPECT_FALSE(kept.known(0));
  EXPECT_FALSE(kept.known(1));
  EXPECT_EQ(mesh.meshBytes(), bytes_before);
  // Each shooter's adds to what is held; the statistics keep the largest set held at once.
  std::vector<ReceiverLinks> more(1);
  more[0].receiver = 0;
  more[0].links = {{0, 0, 0.25}};
  kept.keep(1, more, stats);
  const size_t second = sizeof(ReceiverLinks) + sizeof(StoredLink);
  EXPECT_EQ(mesh.kept_link_bytes, second);
  EXPECT_EQ(stats.stored_links, 5u);
  EXPECT_EQ(stats.stored_link_bytes, first);
  kept.keep(0, links, stats);
  EXPECT_EQ(mesh.kept_link_bytes, first + second);
  EXPECT_EQ(mesh.meshBytes(), bytes_before + first + second);
  EXPECT_EQ(stats.stored_links, 6u);
  EXPECT_EQ(stats.stored_link_bytes, first + second);
}

}  // namespace
}  // namespace rad
