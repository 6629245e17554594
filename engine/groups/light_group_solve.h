#pragma once
// One solve per light group on the all-on bake's mesh, frozen: each group a full shooting solve
// of the scene with only its sources lit, whose links come from the store (no group casts link
// rays again). Every element value is linear in the emission, so the groups add up to the
// all-on answer within the solvers' residuals, and a weighted mix is the weighted sum.
// Cost: with every surface in Haar, one more frozen all-on solve that keeps its refined
// interactions (--links all), through which the groups' shots deposit without rays or oracle;
// otherwise one frozen-mesh solve per group. None when one group holds every source (the all-on
// answer is its answer). Memory: the kept interactions, and one copy of the element values per
// group, held until the outputs are written. The bake's store is only read: what a solve puts
// goes to an overlay in memory (storage/overlay_store.h).
#include "engine/options.h"
#include "engine/scene/light_groups.h"
#include "engine/solver/shooting_solver.h"
#include "storage/element_store.h"

#include <functional>
#include <memory>
#include <vector>

namespace rad {

struct GroupAnswer {
  LightGroup group;
  // The scene with only this group lit, on the heap: the group's readers keep references to it.
  std::unique_ptr<const GroupScene> lit;
  Solution solution;  // on the all-on mesh
  SolveStats stats;
  double solve_s = 0.0;
};

// The shared links' solve, for the report (its shots and stored links are in `stats`).
struct GroupLinksRecord {
  SolveStats stats;
  double solve_s = 0.0;
};

// Throws InputError when the all-on bake paged its hierarchies out (a group needs the mesh in memory).
std::vector<GroupAnswer> solveLightGroups(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& vis,
                                          const storage::ElementStore& store, const BakeOptions& options,
                                          const std::vector<LightGroup>& groups, const Solution& all_on,
                                          const SolveStats& all_on_stats, double elapsed_s,
                                          const std::function<void(const ConvergencePoint&, size_t shots)>& progress = {},
                                          GroupLinksRecord* links_record = nullptr);

}  // namespace rad
