#include "engine/groups/light_group_solve.h"

#include "storage/overlay_store.h"

#include <algorithm>
#include <chrono>

namespace rad {
namespace {

using Clock = std::chrono::steady_clock;

bool everySurfaceHaar(const Solution& s) {
  return std::all_of(s.surfaces.begin(), s.surfaces.end(), [](const Surface& x) { return x.basis == BasisKind::haar; });
}

}  // namespace

std::vector<GroupAnswer> solveLightGroups(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& vis,
                                          const storage::ElementStore& store, const BakeOptions& options,
                                          const std::vector<LightGroup>& groups, const Solution& all_on,
                                          const SolveStats& all_on_stats, double elapsed_s,
                                          const std::function<void(const ConvergencePoint&, size_t)>& progress,
                                          GroupLinksRecord* links_record) {
  if (all_on.paged_out)
    throw InputError("light_groups: the bake paged its mesh out to the store (a memory budget or mesh cache); "
                     "light groups need it in memory: bake without them, or with a larger budget");
  const auto t0 = Clock::now();
  std::vector<GroupAnswer> answers;
  if (groups.size() == 1) {
    // One group holds every source: its answer is the all-on solve's, on the same mesh.
    GroupAnswer& answer = answers.emplace_back();
    answer.group = groups.front();
    answer.lit = std::make_unique<const GroupScene>(groupScene(scene, polygons, answer.group));
    answer.solution = all_on;
    answer.stats = all_on_stats;
    answer.solve_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return answers;
  }
  BakeOptions group_options = frozenMeshOptions(options);
  group_options.mesh_cache_mib = 0.0;
  group_options.points_series = false;
  const auto remaining_s = [&](double offset) { return std::max(1e-9, options.time_limit_s - offset); };
  const auto shifted = [&](double offset) {
    return [&progress, offset](const ConvergencePoint& c, size_t shots) {
      if (!progress) return;
      ConvergencePoint moved = c;
      moved.t_s += offset;
      progress(moved, shots);
    };
  };
  // Haar everywhere: one frozen all-on solve keeps every refined interaction, refined for the
  // sum of the groups' light (which bounds each group's), and each group deposits through them.
  std::optional<KeptLinkTable> shared;
  if (everySurfaceHaar(all_on)) {
    group_options.links = LinkPolicy::all;
    group_options.time_limit_s = remaining_s(elapsed_s);
    const auto start = Clock::now();
    storage::OverlayStore overlay(store);
    ShootingSolver solver(scene, polygons, vis, overlay, group_options);
    solver.loadHierarchies();
    SolveStats stats = solver.solve(shifted(elapsed_s));
    shared = solver.takeKeptLinks();
    if (links_record) *links_record = {std::move(stats), std::chrono::duration<double>(Clock::now() - start).count()};
  }
  for (const LightGroup& group : groups) {
    const auto start = Clock::now();
    const double offset = elapsed_s + std::chrono::duration<double>(start - t0).count();
    // Over the bake's time limit, a group still solves its direct light.
    group_options.time_limit_s = remaining_s(offset);
    GroupAnswer& answer = answers.emplace_back();
    answer.group = group;
    answer.lit = std::make_unique<const GroupScene>(groupScene(scene, polygons, group));
    storage::OverlayStore overlay(store);
    ShootingSolver solver(answer.lit->scene, answer.lit->polygons, vis, overlay, group_options);
    solver.loadHierarchies();
    if (shared) solver.seedKeptLinks(std::move(*shared));
    answer.stats = solver.solve(shifted(offset));
    // A shooter the all-on solve never shot keeps the links this group refined for it.
    if (shared) shared = solver.takeKeptLinks();
    answer.solution = std::move(solver.solution());
    answer.solve_s = std::chrono::duration<double>(Clock::now() - start).count();
  }
  return answers;
}

}  // namespace rad
