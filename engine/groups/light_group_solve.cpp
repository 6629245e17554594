#include "engine/groups/light_group_solve.h"

#include "storage/overlay_store.h"

#include <algorithm>
#include <chrono>

namespace rad {

std::vector<GroupAnswer> solveLightGroups(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& vis,
                                          const storage::ElementStore& store, const BakeOptions& options,
                                          const std::vector<LightGroup>& groups, const Solution& all_on,
                                          double elapsed_s,
                                          const std::function<void(const ConvergencePoint&, size_t)>& progress) {
  using Clock = std::chrono::steady_clock;
  if (all_on.paged_out)
    throw InputError("light_groups: the bake paged its mesh out to the store (a memory budget or mesh cache); "
                     "light groups need it in memory: bake without them, or with a larger budget");
  const auto t0 = Clock::now();
  BakeOptions group_options = frozenMeshOptions(options);
  group_options.mesh_cache_mib = 0.0;
  group_options.points_series = false;
  std::vector<GroupAnswer> answers;
  for (const LightGroup& group : groups) {
    const auto start = Clock::now();
    const double offset = elapsed_s + std::chrono::duration<double>(start - t0).count();
    // Over the bake's time limit, a group still solves its direct light.
    group_options.time_limit_s = std::max(1e-9, options.time_limit_s - offset);
    GroupAnswer& answer = answers.emplace_back();
    answer.group = group;
    answer.lit = std::make_unique<const GroupScene>(groupScene(scene, polygons, group));
    storage::OverlayStore overlay(store);
    ShootingSolver solver(answer.lit->scene, answer.lit->polygons, vis, overlay, group_options);
    solver.loadHierarchies();
    answer.stats = solver.solve([&](const ConvergencePoint& c, size_t shots) {
      if (!progress) return;
      ConvergencePoint shifted = c;
      shifted.t_s += offset;
      progress(shifted, shots);
    });
    answer.solution = std::move(solver.solution());
    answer.solve_s = std::chrono::duration<double>(Clock::now() - start).count();
  }
  return answers;
}

}  // namespace rad
