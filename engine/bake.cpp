// The pipeline of one bake, and nothing else: import → plan → solve → outputs. Planning lives in
// engine/plan, the files it writes in engine/output, the process-wide settings with the program.
#include "engine/bake.h"

#include "engine/core/phase_clock.h"
#include "engine/core/process_settings.h"
#include "engine/groups/group_outputs.h"
#include "engine/groups/light_group_solve.h"
#include "engine/lighting/lighting_report.h"
#include "engine/output/atlas.h"
#include "engine/output/bake_record.h"
#include "engine/output/convergence_svg.h"
#include "engine/output/exr_pages.h"
#include "engine/output/gltf_export.h"
#include "engine/output/lightmap_outputs.h"
#include "engine/output/points_series.h"
#include "engine/output/preview.h"
#include "engine/output/report.h"
#include "engine/output/report_pictures.h"
#include "engine/plan/plan.h"
#include "engine/query/residual.h"
#include "engine/scene/gltf_import.h"
#include "engine/scene/luminaire.h"
#include "engine/scene/polygon.h"
#include "engine/solver/solver.h"
#include "engine/spectral/channel_solve.h"
#include "engine/visibility/visibility.h"
#include "storage/memory_store.h"
#include "storage/snapshot.h"
#include "storage/sqlite_store.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>

namespace rad {
namespace {

using Clock = std::chrono::steady_clock;

// A scene made ready for solving or querying: imported, merged, and its ray scene built.
struct PreparedScene {
  Scene scene;
  std::vector<Polygon> polygons;
  std::unique_ptr<Visibility> visibility;
};

PreparedScene prepare(const std::filesystem::path& path, const BakeOptions& options, PhaseClock* clock) {
  PreparedScene p;
  if (clock) clock->start("import");
  p.scene = loadGltf(path);
  attachLightFiles(p.scene, options.light_files);
  if (options.sky_horizontal_illuminance_lux > 0.0) p.scene.sky = overcastSky(options.sky_horizontal_illuminance_lux);
  if (clock) clock->stop();
  if (clock) clock->start("merge");
  MergeOptions merge;
  merge.merge = options.input_geometry == InputGeometry::polygons;
  OverlapStats overlaps;
  p.polygons = mergeCoplanarTriangles(p.scene, merge, &overlaps);
  if (overlaps.trimmed + overlaps.removed > 0)
    p.scene.warnings.push_back("coplanar overlap: " + std::to_string(overlaps.trimmed + overlaps.removed) +
                               " polygon(s) lie under smaller ones facing the same way (" +
                               std::to_string(overlaps.removed) +
                               " wholly); each overlap is the smaller one's surface, the larger's part under it is left out");
  if (clock) clock->stop();
  if (clock) clock->start("visibility_build");
  p.visibility = makeVisibility(options.visibility, p.scene, p.polygons, options.voxel_size);
  if (clock) clock->stop();
  return p;
}

bool hasEmitters(const Scene& scene) {
  for (const auto& m : scene.materials)
    if (luminance(m.luminance) > 0.0) return true;
  return false;
}

// The element store of a bake: the checkpoint file in the output folder, or memory when
// checkpoints are off. A new bake starts a new file; a resumed one continues the old.
struct CheckpointStore {
  std::unique_ptr<storage::ElementStore> store;
  bool resumed_from_file = false;
};

CheckpointStore openCheckpointStore(const std::filesystem::path& out_dir, const BakeOptions& options,
                                    std::vector<std::string>& warnings) {
  CheckpointStore c;
  if (options.checkpoint_interval_s <= 0.0) {
    c.store = std::make_unique<storage::MemoryStore>();
    return c;
  }
  const auto file = out_dir / "checkpoint.sqlite";
  const bool exists = std::filesystem::exists(file);
  if (options.resume && !exists)
    warnings.push_back("no checkpoint in " + out_dir.string() + ": the bake started over");
  if (!options.resume)
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(file.string() + suffix);
  storage::SqliteStoreOptions store_options;
  // The solution itself is in memory; the cache only spares re-reading link lists.
  store_options.cache_bytes = storeCacheBytes(budgetBytes(options));
  if (budgetBytes(options) > 0) store_options.mmap_bytes = store_options.cache_bytes;
  // Paged, the evicted hierarchies pass through the store: its cache and mapped window would
  // otherwise hold in memory what the mesh cache put out of it.
  if (const size_t mesh_cache = options.meshCacheBytes(); mesh_cache > 0) {
    store_options.cache_bytes = std::min(store_options.cache_bytes, std::max<size_t>(mesh_cache / 4, size_t{1} << 16));
    store_options.mmap_bytes = store_options.cache_bytes;
  }
  c.store = std::make_unique<storage::SqliteStore>(file, store_options);
  c.resumed_from_file = options.resume && exists;
  return c;
}

// The gathering solver's refusals (its Haar-only basis, max_links) name the scene; the shooting
// solver's errors pass as they are.
template <class F>
auto namingTheSceneForGathering(const std::string& scene_name, const BakeOptions& options, F&& f) {
  try {
    return f();
  } catch (const InputError& e) {
    if (options.solver != SolverKind::gathering) throw;
    throw InputError(scene_name + ": " + e.what());
  }
}

struct Solved {
  SolveStats stats;
  std::optional<spectral::ChannelSolveStats> channels;  // a spectral bake's channel groups
};

// The shooting (or gathering) solve, then a spectral bake's channel groups, whose passes continue
// the luminance solve's series. `series` hears the solve's progress as `progress` does.
Solved solve(const std::string& scene_name, const PreparedScene& p, const Plan& plan, const BakeOptions& options,
             Solver& solver, storage::ElementStore& store, PointSeries* series,
             const ProgressCallback& progress, bool resumed, PhaseClock& clock) {
  const auto report_progress = [&](const ConvergencePoint& c, size_t shots) {
    // A spectral bake's answer exists only once its channel groups are solved: one final row.
    if (series && !plan.spectral_solve) series->offer(solver.solution(), c.t_s, c.unshot_fraction, false);
    if (progress) progress({"solve", c.t_s, c.unshot_fraction, c.elements, shots});
  };
  // The channel groups each converge from the emission again: their own phase, not the series.
  const auto report_channel_progress = [&](const ConvergencePoint& c, size_t shots) {
    if (progress) progress({"spectral_solve", c.t_s, c.unshot_fraction, c.elements, shots});
  };
  clock.start(resumed ? "solve_resumed" : "solve");
  Solved solved;
  SolveStats& stats = solved.stats;
  stats = namingTheSceneForGathering(scene_name, options, [&] { return solver.solve(report_progress); });
  clock.stop();
  if (plan.spectral_solve) {
    clock.start("spectral_solve");
    std::optional<spectral::ChannelSolveStats>& channels = solved.channels;
    channels = spectral::solveChannels(p.scene, p.polygons, *p.visibility, store, plan.solve_options,
                                       *plan.spectral_scene, solver.solution(), stats.convergence.back().t_s,
                                       report_channel_progress);
    clock.stop();
    // One series and one count: the channel solves' passes continue the luminance solve's.
    accumulateStats(stats, channels->total, 0.0, stats.convergence.empty() ? 0 : stats.convergence.back().pass);
  }
  return solved;
}

// The spec's light groups resolved against the scene, before anything is solved: a member that
// names nothing is an error now, not after the solve.
std::vector<LightGroup> lightGroupsOf(const PreparedScene& p, const Plan& plan, const BakeOptions& options,
                                      const std::string& scene_name) {
  if (!options.light_groups.enabled()) {
    if (!options.light_groups.scenes.empty())
      throw InputError(scene_name + ": light_scenes mix light groups, and the spec defines none (light_groups)");
    return {};
  }
  if (plan.spectral_solve)
    throw InputError(scene_name + ": light_groups: a spectral bake solves its channels in groups of its own; "
                     "bake the light groups with --spectral rgb");
  if (options.solver != SolverKind::shooting)
    throw InputError(scene_name + ": light_groups are solved on the shooting solver's mesh and links; "
                     "bake them with --solver shooting");
  return resolveLightGroups(p.scene, p.polygons, options.light_groups, scene_name);
}

// Each group's texel method over its solution, for its lightmap pages.
struct GroupTexels {
  std::vector<std::unique_ptr<TexelIrradiance>> methods;
  std::vector<GroupTexelSource> sources;
};

GroupTexels groupTexels(const std::vector<GroupAnswer>& groups, const BakeOptions& options, const Visibility& vis) {
  GroupTexels t;
  for (const GroupAnswer& g : groups) {
    t.methods.push_back(makeTexelIrradiance(options.lightmap_texels, g.lit->scene, g.lit->polygons, g.solution, vis));
    t.sources.push_back({g.group.name, g.group.folder, &g.solution, t.methods.back().get()});
  }
  return t;
}

// The solver the spec names, on a fresh mesh.
std::unique_ptr<Solver> createSolver(const std::string& scene_name, const PreparedScene& p, const BakeOptions& options,
                                     storage::ElementStore& store) {
  return namingTheSceneForGathering(scene_name, options,
                                    [&] { return Solver::create(p.scene, p.polygons, *p.visibility, store, options); });
}

// convergence.svg and preview.png, seen from the scene's first camera when it has one.
PreviewView writeConvergenceAndPreview(const PreparedScene& p, const Solution& solution, const SolveStats& stats,
                                       const TexelIrradiance& texels, const std::filesystem::path& out_dir) {
  std::vector<ConvergenceSample> samples;
  for (const auto& c : stats.convergence) samples.push_back({c.t_s, c.residual});
  writeConvergenceSvg(samples, out_dir / "convergence.svg");
  std::optional<Camera> camera;
  if (!p.scene.cameras.empty()) camera = p.scene.cameras.front();
  const int width = 512;
  const int height = std::clamp(static_cast<int>(width / (camera ? camera->aspect : 4.0 / 3.0)), 64, 1024);
  return renderPreview(p.scene, p.polygons, solution, *p.visibility, camera, width, height, out_dir / "preview.png",
                       &texels);
}

}  // namespace

BakeSummary bake(const std::filesystem::path& scene_path, const std::filesystem::path& out_dir,
                 const BakeOptions& options, const std::vector<IlluminancePoint>& points,
                 const ProgressCallback& progress) {
  const auto t0 = Clock::now();
  checkTexelDensityOptions(options);  // before the solve, not after it
  // The thread limit the caller's ProcessSettings would hold (engine/core/process_settings.h).
  std::optional<ProcessSettings> threads;
  if (!ProcessSettings::held()) threads.emplace(options, ProcessSettings::Scope::threads_only);
  PhaseClock clock([&](const std::string& phase) {
    if (progress) progress({phase, 0.0, 1.0, 0, 0});
  });
  PreparedScene p = prepare(scene_path, options, &clock);
  BakeSummary summary;
  summary.warnings = p.scene.warnings;
  const std::string scene_name = scene_path.filename().string();
  if (p.scene.lights.empty() && !p.scene.sky && !hasEmitters(p.scene))
    summary.warnings.push_back("no light in " + scene_name +
                               ": no punctual light, no sky and no emissive material; the lightmaps are black");

  Plan plan = makePlan(p.scene, p.polygons, options, scene_name, clock);
  const std::vector<LightGroup> light_groups = lightGroupsOf(p, plan, options, scene_name);
  std::filesystem::create_directories(out_dir / "lightmaps");
  const CheckpointStore checkpoints = openCheckpointStore(out_dir, options, summary.warnings);
  storage::ElementStore& store = *checkpoints.store;
  const std::unique_ptr<Solver> solver = createSolver(scene_name, p, plan.solve_options, store);
  plan.memory = planMemoryOf(p.scene, scene_name, options, *solver);

  std::optional<PointSeries> series;
  if (options.points_series && !points.empty())
    series.emplace(out_dir / "illuminance_series.csv", points, p.scene, p.polygons, *p.visibility);
  const bool resumed = checkpoints.resumed_from_file && solver->hasCheckpoint();
  const Solved solved =
      solve(scene_name, p, plan, options, *solver, store, series ? &*series : nullptr, progress, resumed, clock);
  const SolveStats& stats = solved.stats;
  const Solution& solution = solver->solution();
  if (series && !stats.convergence.empty())
    series->offer(solution, stats.convergence.back().t_s, stats.convergence.back().unshot_fraction, true);
  addSolveWarnings(summary.warnings, stats, options, plan.memory);

  clock.start("residual_estimate");
  summary.residual_estimate = estimateResidual(p.scene, p.polygons, solution, *p.visibility);
  clock.stop();

  std::vector<GroupAnswer> groups;
  GroupLinksRecord group_links;
  if (!light_groups.empty()) {
    clock.start("light_groups");
    const double offset = stats.convergence.empty() ? 0.0 : stats.convergence.back().t_s;
    groups = solveLightGroups(p.scene, p.polygons, *p.visibility, store, plan.solve_options, light_groups, solution,
                              stats, offset, [&](const ConvergencePoint& c, size_t shots) {
                                if (progress) progress({"light_groups", c.t_s, c.unshot_fraction, c.elements, shots});
                              }, &group_links);
    clock.stop();
  }

  clock.start("lightmaps");
  BakeOptions lightmap_options = options;
  if (plan.memory) lightmap_options.lightmap_page_size = plan.memory->page_size;
  const auto texels = makeTexelIrradiance(options.lightmap_texels, p.scene, p.polygons, solution, *p.visibility,
                                          options.directional_lightmaps);
  const GroupTexels group_texels = groupTexels(groups, options, *p.visibility);
  std::optional<DirectionTexels> directions;
  if (options.directional_lightmaps) directions.emplace(dynamic_cast<const GatheredTexels&>(*texels));
  const LightmapOutputs lightmaps = writeLightmapOutputs(p.scene, p.polygons, solution, lightmap_options, *texels,
                                                         out_dir, group_texels.sources,
                                                         directions ? &*directions : nullptr);
  summary.warnings.insert(summary.warnings.end(), lightmaps.warnings.begin(), lightmaps.warnings.end());
  clock.stop();

  clock.start("preview");
  const PreviewView preview = writeConvergenceAndPreview(p, solution, stats, *texels, out_dir);
  clock.stop();

  if (!points.empty()) {
    clock.start("illuminance_points");
    writeIlluminanceFile(out_dir / "illuminance.csv", points,
                         illuminanceAt(p.scene, p.polygons, *p.visibility, solution, points));
    clock.stop();
  }

  clock.start("lighting");
  const nlohmann::json lighting = lightingResults(p.scene, p.polygons, *p.visibility, solution, options.lighting, out_dir);
  std::vector<nlohmann::json> group_lighting;
  for (const GroupAnswer& g : groups)
    group_lighting.push_back(
        groupLightingResults(g.lit->scene, g.lit->polygons, *p.visibility, g.solution, options.lighting));
  clock.stop();
  writeGroupStores(out_dir, groups);

  storage::saveSnapshot(store, out_dir / "store.bin");
  store.checkpoint();
  writeBakeRecord(out_dir, scene_path, options, p.polygons.size(), solution.surfaces.size(), p.visibility->report());

  const BakeRun run{scene_path, p.scene, p.polygons, *p.visibility, plan, options, *solver, stats,
                    solved.channels ? &*solved.channels : nullptr, resumed, lightmaps.atlas, lightmaps.pages,
                    lightmaps.glb, store, clock, preview};
  summarize(run, t0, summary);
  nlohmann::json report = reportJson(run, summary);
  report["lighting"] = lighting;
  if (!groups.empty()) {
    report["light_groups"] = lightGroupsJson(groups, lightmaps.groups, group_lighting);
    report["light_scenes"] = lightScenesJson(options.light_groups.scenes, report["light_groups"]);
    if (group_links.stats.shots > 0) report["light_group_links"] = groupLinksJson(group_links);
  }
  writeJson(out_dir / "report.json", report);
  writeReportPicturesAndHtml(run, *texels, report, out_dir);
  return summary;
}

namespace {

std::vector<double> illuminanceFromStore(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& vis,
                                         const std::filesystem::path& store_file, const BakeOptions& solution_options,
                                         const std::vector<IlluminancePoint>& points, QueryScope scope) {
  storage::MemoryStore store;
  try {
    storage::loadSnapshot(store, store_file);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  SolverMesh mesh(scene, polygons, vis, store, solution_options);
  mesh.loadHierarchies();
  return illuminanceAt(scene, polygons, vis, mesh.solution, points, scope);
}

}  // namespace

std::vector<double> illuminanceFromBake(const std::filesystem::path& bake_dir,
                                        const std::vector<IlluminancePoint>& points, QueryScope scope,
                                        const LightMix& mix) {
  const BakeRecord record(bake_dir);
  const std::filesystem::path source = record.source();
  // The lights, the sky and the light groups the bake was given come back with it.
  const BakeOptions lighting = record.lighting();
  PreparedScene p = prepare(source, lighting, nullptr);
  if (p.polygons.size() != record.polygons())
    throw InputError(source.string() + ": the scene has changed since it was baked into " + bake_dir.string());
  if (mix.empty())
    return illuminanceFromStore(p.scene, p.polygons, *p.visibility, bake_dir / "store.bin", record.solutionOptions(),
                                points, scope);
  const std::vector<LightGroup> groups =
      lighting.light_groups.enabled()
          ? resolveLightGroups(p.scene, p.polygons, lighting.light_groups, source.filename().string())
          : std::vector<LightGroup>{};
  std::vector<double> sum(points.size(), 0.0);
  for (const auto& [name, weight] : mix) {
    const auto g = std::find_if(groups.begin(), groups.end(), [&](const LightGroup& x) { return x.name == name; });
    if (g == groups.end())
      throw InputError(bake_dir.string() + ": no light group '" + name + "' (the bake's groups: " +
                       (groups.empty() ? "none: the bake had no light_groups" : lightGroupNames(groups)) + ")");
    const GroupScene lit = groupScene(p.scene, p.polygons, *g);
    const std::vector<double> lux = illuminanceFromStore(lit.scene, lit.polygons, *p.visibility,
                                                         bake_dir / groupStoreUri(g->folder), record.solutionOptions(), points, scope);
    for (size_t i = 0; i < sum.size(); ++i) sum[i] += weight * lux[i];
  }
  return sum;
}

}  // namespace rad
