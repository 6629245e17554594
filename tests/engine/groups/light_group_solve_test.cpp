// The light groups' solves on the all-on mesh, frozen, in a closed room lit by an emissive panel
// and a point light as two groups: their answers add up to the all-on solve's leaf by leaf
// (measured: Haar -0.12% over the area, worst leaf 3.9%; linear +0.01%, 1.1%), and in Haar the
// groups deposit through the interactions one frozen all-on solve kept, while the linear basis
// solves each group on its own.
#include "engine/groups/light_group_solve.h"
#include "engine/mesh/hierarchy.h"
#include "engine/mesh/surfaces_at.h"
#include "engine/scene/polygon.h"
#include "engine/visibility/embree_scene.h"
#include "storage/memory_store.h"
#include "tests/engine/scene_fixtures.h"

#include <gtest/gtest.h>

#include <iostream>

namespace rad {
namespace {

class GroupSolve : public ::testing::TestWithParam<BasisKind> {};

TEST_P(GroupSolve, GroupsAddUpToTheAllOnSolveLeafByLeaf) {
  Scene scene;
  test::addClosedBox(scene, {0, 0, 0}, {4, 3, 3}, test::addMaterial(scene, 0.6));
  const uint32_t panel = test::addMaterial(scene, 0.5, 100.0);
  scene.materials[panel].name = "panel";
  test::addQuad(scene, {0.5, 2.99, 1.0}, {1.5, 2.99, 1.0}, {1.5, 2.99, 2.0}, {0.5, 2.99, 2.0}, panel);
  scene.lights.push_back(test::pointLight({3.0, 2.0, 1.5}, 80.0));
  scene.lights.back().name = "lamp";
  const std::vector<Polygon> polygons = mergeCoplanarTriangles(scene);
  const EmbreeScene vis(scene, polygons);
  storage::MemoryStore store;
  BakeOptions options;
  options.basis = GetParam();
  options.residual = 0.005;
  options.oracle_tolerance = 1e-3;  // a coarse mesh: seconds, not a minute, under ASan's tenfold
  ShootingSolver all_on(scene, polygons, vis, store, options);
  const SolveStats all_on_stats = all_on.solve();
  ASSERT_TRUE(all_on_stats.converged);

  LightGroupOptions spec;
  spec.groups = {{"panel", {"panel"}}, {"lamp", {"lamp"}}};
  const std::vector<LightGroup> groups = resolveLightGroups(scene, polygons, spec, "room");
  ASSERT_EQ(groups.size(), 2u);
  GroupLinksRecord shared;
  const std::vector<GroupAnswer> answers =
      solveLightGroups(scene, polygons, vis, store, options, groups, all_on.solution(), all_on_stats, 0.0, {}, &shared);
  ASSERT_EQ(answers.size(), 2u);
  const bool haar = GetParam() == BasisKind::haar;
  EXPECT_EQ(shared.stats.shots > 0, haar);
  EXPECT_EQ(shared.stats.stored_links > 0, haar);
  for (const GroupAnswer& a : answers) {
    EXPECT_TRUE(a.stats.converged) << a.group.name;
    // Through the kept interactions, every shot of a shooter the kept solve knew is a reuse.
    if (haar) EXPECT_GT(a.stats.reused_shots, a.stats.shots / 2) << a.group.name;
    else EXPECT_EQ(a.stats.reused_shots, 0u) << a.group.name;
    EXPECT_EQ(elementCount(a.solution), elementCount(all_on.solution())) << "the mesh is frozen";
  }
  double worst = 0.0, sum_groups = 0.0, sum_all = 0.0;
  const auto& reference = all_on.solution().hierarchies;
  for (size_t s = 0; s < reference.size(); ++s)
    for (size_t k = 0; k < reference[s].elements.size(); ++k) {
      const Element& e = reference[s].elements[k];
      if (!e.isLeaf()) continue;
      const double area = e.coverage * elementArea(polygons[all_on.solution().surfaces[s].polygon].frame, e);
      const double total = luminance(answers[0].solution.hierarchies[s].elements[k].irradiance) +
                           luminance(answers[1].solution.hierarchies[s].elements[k].irradiance);
      const double expected = luminance(e.irradiance);
      sum_groups += total * area;
      sum_all += expected * area;
      if (expected > 1.0) worst = std::max(worst, std::abs(total / expected - 1.0));
    }
  std::cout << "[ groups ] sum / all-on - 1: " << sum_groups / sum_all - 1.0 << " over the area, worst leaf " << worst << "\n";
  EXPECT_NEAR(sum_groups / sum_all, 1.0, 0.01);
  EXPECT_LT(worst, 0.06) << "the worst leaf (over 1 lx) of the groups' sum against the all-on solve";
}

INSTANTIATE_TEST_SUITE_P(Bases, GroupSolve, ::testing::Values(BasisKind::haar, BasisKind::linear),
                         [](const auto& info) { return basisName(info.param); });

}  // namespace
}  // namespace rad
