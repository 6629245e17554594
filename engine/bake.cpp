#include "engine/bake.h"

#include "engine/core/memory.h"
#include "engine/lightmap/atlas.h"
#include "engine/lightmap/exr_pages.h"
#include "engine/lightmap/gltf_export.h"
#include "engine/output/convergence_svg.h"
#include "engine/output/preview.h"
#include "engine/plan.h"
#include "engine/scene/gltf_import.h"
#include "engine/scene/luminaire.h"
#include "engine/scene/polygon.h"
#include "engine/solver/gathering_solver.h"
#include "engine/solver/shooting_solver.h"
#include "engine/spectral/channel_solve.h"
#include "engine/spectral/spectral_plan.h"
#include "engine/visibility/visibility.h"
#include "storage/memory_store.h"
#include "storage/sqlite_store.h"
#include "storage/snapshot.h"

#include <nlohmann/json.hpp>
#include <malloc.h>
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <fstream>
#include <iomanip>
#include <optional>
#include <thread>

namespace rad {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

double cpuSeconds() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// Wall and CPU time of each phase, in the order they ran.
class PhaseClock {
 public:
  // `on_start` hears the name of each phase as it begins (the job runner shows it).
  explicit PhaseClock(std::function<void(const std::string&)> on_start = {})
      : on_start_(std::move(on_start)) {}
  void start(std::string name) {
    name_ = std::move(name);
    if (on_start_) on_start_(name_);
    wall0_ = Clock::now();
    cpu0_ = cpuSeconds();
  }
  void stop() {
    phases_.push_back({{"phase", name_},
                       {"wall_s", std::chrono::duration<double>(Clock::now() - wall0_).count()},
                       {"cpu_s", cpuSeconds() - cpu0_}});
  }
  const json& phases() const { return phases_; }

 private:
  std::function<void(const std::string&)> on_start_;
  std::string name_;
  Clock::time_point wall0_;
  double cpu0_ = 0.0;
  json phases_ = json::array();
};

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

const char* solverName(const BakeOptions& o) { return o.solver == SolverKind::gathering ? "gathering" : "shooting"; }

// The links the solve kept: gathering keeps all of them whatever --links says.
const char* linkPolicyName(const BakeOptions& o) {
  if (o.solver == SolverKind::gathering) return "all";
  switch (o.links) {
    case LinkPolicy::none: return "none";
    case LinkPolicy::top: return "top";
    case LinkPolicy::all: return "all";
  }
  return "top";
}

json visibilityPlanJson(const VisibilityReport& r) {
  static const std::map<std::string, std::string> how = {
      {"embree", "Embree rays: every shadow query (per quadrature pair, light, sky sample) exact"},
      {"voxel", "OpenVDB grid walked by its DDA, no shadow ray cast: exact where the hybrid's grid is "
                "sure, otherwise blocked by a cell whose one polygon's plane the segment crosses or by a "
                "cell several polygons share away from the ends; approximate near edges and corners"},
      {"hybrid", "OpenVDB grid decides what it is sure of (clear: every occupied cell crossed holds one "
                 "plane the segment stays clear of; blocked: the segment crosses a triangle spanning a "
                 "whole cell), Embree rays answer the rest; the answers are Embree's"}};
  json out = {{"component", r.component},
              {"how", how.at(r.component)},
              {"first_hit_queries", "embree (link discovery, the preview)"},
              {"shadow_queries", r.shadow_queries},
              {"embree_rays", r.embree_rays}};
  if (r.has_grid) {
    out["grid"] = {{"voxel_size_m", r.voxel_size_m}, {"active_voxels", r.active_voxels}, {"memory_bytes", r.grid_bytes}};
    out["grid_decided"] = {{"clear", r.grid_clear}, {"blocked", r.grid_blocked}};
    if (r.component == "hybrid") out["embree_decided"] = r.shadow_queries - r.grid_clear - r.grid_blocked;
  }
  return out;
}

json basisPlanJson(const BakeOptions& o) {
  static const char* const kSeedNames[] = {"M1", "M2", "M3"};
  const int order = basisOrder(o.basis);
  const double aspect = o.strip_aspect;
  return {{"name", basisName(o.basis)},
          {"seed_name", kSeedNames[order - 1]},
          {"functions", basisSize(o.basis)},
          {"receiver_quadrature", basisQuadratureOrder(o.basis, o.receiver_quadrature)},
          {"shooter_subcells", order},
          {"transfer_quadrature", 3},
          {"strip_aspect", aspect > 0.0 && std::isfinite(aspect) ? json(aspect) : json("quadtree only")}};
}

// Refined interactions computed and not kept for reuse.
size_t discardedInteractions(const BakeOptions& o, const SolveStats& stats) {
  return o.solver == SolverKind::shooting && o.links != LinkPolicy::all ? stats.refined_interactions : 0;
}

// The plan's basis, kernel, visibility, solver and links entries with what the solve did: the
// basis's quadratures, the grid and who answered the shadow queries, counts, and what
// gathering does to the link policy.
json withSolveNumbers(json plan, const BakeOptions& o, const SolveStats& stats, const VisibilityReport& vis) {
  plan["chosen"]["visibility"].update(visibilityPlanJson(vis));
  plan["chosen"]["basis"].update(basisPlanJson(o));
  const std::string order = std::to_string(basisQuadratureOrder(o.basis, o.receiver_quadrature));
  plan["chosen"]["kernel"] = "Galerkin: Gauss-Legendre " + order + "x" + order +
                             " on the receiver, Lambert closed form on the emitter element" +
                             (o.basis == BasisKind::haar ? std::string()
                                                         : " (on each of its Gauss sub-cells where its radiosity varies)");
  json& solver = plan["chosen"]["solver"];
  json& links = plan["chosen"]["links"];
  if (o.solver == SolverKind::gathering) {
    solver["iterations"] = stats.iterations;
    solver["rounds"] = stats.passes;
    solver["limits"] = "haar basis and RGB only (others are refused); at most max_links = " +
                       std::to_string(o.max_links) + " links";
    links["type"] = "all";
    links["how"] = "gathering keeps every refined link (receiver element, source element, kernel with its "
                   "visibility), whatever --links says; the top-level links find the pairs";
  } else {
    solver["shots"] = stats.shots;
    solver["passes"] = stats.passes;
  }
  links["top_level_links"] = stats.top_level_links;
  links["stored_links"] = stats.stored_links;
  links["stored_link_bytes"] = stats.stored_link_bytes;
  if (o.solver == SolverKind::shooting && o.links == LinkPolicy::all) links["reused_shots"] = stats.reused_shots;
  return plan;
}

// The shooting solve's paged working set: how well it held the hierarchies each shot needed.
// ... and how the outputs read them back afterwards (through a cache of the same limit).
json meshCacheJson(size_t limit_bytes, const PagerCounters& c, const OutputCacheCounters& outputs) {
  return {{"limit_bytes", limit_bytes},
          {"peak_resident_bytes", c.peak_resident_bytes},
          {"hits", c.hits},
          {"misses", c.misses},
          {"hit_rate", c.hitRate()},
          {"evictions", c.evictions},
          {"records_put", c.puts},
          {"outputs", {{"hits", outputs.hits}, {"misses", outputs.misses}, {"peak_resident_bytes", outputs.peak_bytes}}}};
}

// The element store of a bake: the checkpoint file in the output folder, or memory when
// checkpoints are off. A new bake starts a new file; a resumed one continues the old.
struct CheckpointStore {
  std::unique_ptr<storage::ElementStore> store;
  bool resumed_from_file = false;
};

constexpr size_t kMiB = size_t{1} << 20;

size_t budgetBytes(const BakeOptions& o) { return static_cast<size_t>(o.memory_budget_mib * double(kMiB)); }

// What the element store may keep in memory: its record cache and SQLite's mapped read window
// (mapped pages count as resident). Under a budget, a sixteenth of it each.
size_t storeCacheBytes(size_t budget) { return budget > 0 ? budget / 16 : size_t{64} << 20; }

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

// Under a budget, glibc's allocator gives freed blocks back: by default it raises its mmap
// threshold to the largest block freed so far (up to 32 MiB), after which the paged solve's
// hierarchies (megabytes each, read and dropped shot after shot) come from the heap, which keeps
// their freed pages. 10k building, quadratic, oracle 3e-5, 50 MiB budget: peak 61.0 MiB by the
// fourth shot with the default, 53.2 MiB over the first 17 shots with these thresholds.
void returnFreedBlocksToTheSystem() {
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024);
}

// How a memory budget is shared. `base` is measured once the scene, its ray-tracing index and
// the solver's starting mesh are in memory; a lightmap page (float RGB and a fill mask) and the
// outputs' working memory (the residual estimate, the atlas, the store's last commit: an eighth
// of the budget; and the glTF writer's index and source, which grow with the scene) are set aside;
// the store's cache and mapped window are its own; the rest is the mesh's (the paged solve's
// cache, or ShootingSolver::setMeshByteLimit), in whole MiB so that a few pages more or less
// measured in `base` rarely move where the mesh stops.
struct MemoryPlan {
  size_t budget = 0, base = 0, page = 0, outputs = 0, glb = 0, store = 0, mesh = 0;  // glb: in outputs
  int page_size = 0;
};

size_t lightmapPageBytes(int size) { return size_t(size) * size * (3 * sizeof(float) + 1); }

// What the outputs hold beyond an eighth of the budget: the glb writer's index of the triangles
// (12 to 20 B each: which polygon, which output primitive), the atlas's charts (24 B a surface),
// and the source re-read for what the output keeps of it (its file's bytes, twice while tinygltf
// parses them); the vertices are streamed to the file. Checked on the generated buildings at their
// least budgets (MemoryBudget.*, and the 1M building under 2 GiB: RESULTS.md).
constexpr size_t kGlbWriterBytesPerTriangle = 64;

size_t glbWriterBytes(size_t triangles, size_t source_file_bytes) {
  return kGlbWriterBytesPerTriangle * triangles + 2 * source_file_bytes;
}

// The shares of a budget of `budget` bytes, before the mesh's.
MemoryPlan memorySharesOf(size_t budget, const BakeOptions& o, size_t base, size_t glb) {
  MemoryPlan m;
  m.budget = budget;
  m.base = base;
  // A page takes at most an eighth of the budget (down to 256 × 256): more, smaller pages.
  m.page_size = o.lightmap_page_size;
  while (m.page_size > 256 && lightmapPageBytes(m.page_size) > budget / 8) m.page_size /= 2;
  m.page = lightmapPageBytes(m.page_size);
  m.glb = glb;
  m.outputs = budget / 8 + m.glb;
  m.store = o.checkpoint_interval_s > 0.0 ? 2 * storeCacheBytes(budget) : 0;
  return m;
}

// The least mesh share of a paged solve: the cache holds at least the hierarchies a shot pins
// (the shooter and each thread's receiver), beyond its limit if need be; the rest is the store's.
constexpr size_t kLeastMeshCacheBytes = size_t{1} << 20;

// What the budget must hold besides the mesh's growth: room for at least twice the starting mesh,
// or, paged, the least cache (the starting mesh, counted in `base`, goes out to the store as the
// solve's hierarchies come in, and they reuse its memory).
size_t memoryNeeded(const MemoryPlan& m, size_t mesh_now, bool paged) {
  return m.base + m.page + m.outputs + m.store + (paged ? kLeastMeshCacheBytes : 2 * mesh_now);
}

MemoryPlan planMemory(const std::string& scene_name, const BakeOptions& o, size_t base, size_t mesh_now,
                      size_t glb) {
  MemoryPlan m = memorySharesOf(budgetBytes(o), o, base, glb);
  const bool paged = o.pagedUnderBudget();
  if (m.budget < memoryNeeded(m, mesh_now, paged)) {
    // The smallest budget, in whole MiB, that holds its own shares (they grow with it).
    size_t least = base / kMiB + 1;
    while (least * kMiB < memoryNeeded(memorySharesOf(least * kMiB, o, base, glb), mesh_now, paged)) ++least;
    const auto mib = [](size_t bytes) { return std::to_string((bytes + kMiB - 1) / kMiB); };
    throw InputError(scene_name + ": a memory budget of " + mib(m.budget) + " MiB is too small: the scene, its "
                     "ray-tracing index and the solver's starting mesh take " + mib(base) + " MiB and a " +
                     std::to_string(m.page_size) + "² lightmap page " + mib(m.page) +
                     " MiB; this bake needs at least " + std::to_string(least) + " MiB");
  }
  const size_t share = m.budget - base - m.page - m.outputs - m.store;
  // An in-memory store (no checkpoints) holds a copy of every hierarchy's record besides the
  // hierarchy itself, which meshBytes counts twice (the vectors' spare capacity).
  m.mesh = (o.checkpoint_interval_s > 0.0 ? share : share / 3 * 2) / kMiB * kMiB;
  return m;
}

json memoryPlanJson(const MemoryPlan& m, const SolveStats& stats, size_t mesh_bytes) {
  return {{"budget_bytes", m.budget},
          {"measured_base_bytes", m.base},
          {"lightmap_page_bytes", m.page},
          {"lightmap_page_size", m.page_size},
          {"outputs_bytes", m.outputs},
          {"glb_writer_bytes", m.glb},
          {"store_cache_bytes", m.store},
          {"mesh_limit_bytes", m.mesh},
          {"mesh_bytes", mesh_bytes},
          {"mesh_frozen", stats.mesh_frozen_by_budget},
          {"mesh_frozen_at_elements", stats.mesh_frozen_at_elements},
          {"direct_coarsening", stats.direct_coarsening}};
}

json convergenceJson(const std::vector<ConvergencePoint>& series) {
  json out = json::array();
  for (const auto& c : series)
    out.push_back({{"t_s", c.t_s},
                   {"residual", c.residual},
                   {"unshot_fraction", c.unshot_fraction},
                   {"elements", c.elements},
                   {"rss_bytes", c.rss_bytes},
                   {"pass", c.pass}});
  return out;
}

void writeJson(const std::filesystem::path& path, const json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

std::vector<double> illuminanceAt(const PreparedScene& p, const Solution& solution,
                                  const std::vector<IlluminancePoint>& points,
                                  GatherScope scope = GatherScope::seen) {
  // Each point's value is the one it has alone (the query reads the solution and casts rays,
  // nothing shared is written): the values do not depend on the threads.
  std::vector<IrradianceQuery> queries;
  queries.reserve(points.size());
  for (const IlluminancePoint& point : points) queries.push_back({point.position, glm::normalize(point.normal)});
  const std::vector<Rgb> e = gatherIrradianceAt(p.scene, p.polygons, solution, *p.visibility, queries, true, scope);
  std::vector<double> lux(points.size());
  std::transform(e.begin(), e.end(), lux.begin(), [](const Rgb& c) { return luminance(c); });
  return lux;
}

void writeIlluminanceFile(const std::filesystem::path& path, const std::vector<IlluminancePoint>& points,
                          const std::vector<double>& lux) {
  std::ofstream out(path);
  writeIlluminanceCsv(out, points, lux);
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

// The illuminance at the calculation points as the solve goes, one row per record: solve time
// (less the time spent here), unshot fraction, then one column per point.
class PointSeries {
 public:
  PointSeries(const std::filesystem::path& path, const std::vector<IlluminancePoint>& points)
      : path_(path), points_(points), out_(path) {
    out_ << "t_s,unshot_fraction";
    for (size_t i = 0; i < points.size(); ++i) out_ << ",p" << i;
    out_ << "\n";
    if (!out_) throw std::runtime_error(path.string() + ": cannot write");
  }

  // Records when the solve time has reached the next mark (or `last`).
  void offer(const PreparedScene& p, const Solution& solution, double t_s, double unshot_fraction, bool last) {
    const double t = t_s - spent_s_;
    if (!last && t < next_s_) return;
    const auto t0 = Clock::now();
    const std::vector<double> lux = illuminanceAt(p, solution, points_);
    out_ << std::setprecision(9) << t << ',' << unshot_fraction;
    for (double e : lux) out_ << ',' << e;
    out_ << "\n" << std::flush;
    if (!out_) throw std::runtime_error(path_.string() + ": cannot write");
    spent_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
    next_s_ = std::max(kGrowth * t, t + kMinStep_s);
  }

 private:
  static constexpr double kGrowth = 1.3;
  static constexpr double kMinStep_s = 0.2;
  std::filesystem::path path_;
  const std::vector<IlluminancePoint>& points_;
  std::ofstream out_;
  double spent_s_ = 0.0;
  double next_s_ = 0.0;
};

}  // namespace

BakeSummary bake(const std::filesystem::path& scene_path, const std::filesystem::path& out_dir,
                 const BakeOptions& options, const std::vector<IlluminancePoint>& points,
                 const ProgressCallback& progress) {
  const auto t0 = Clock::now();
  if (budgetBytes(options) > 0) returnFreedBlocksToTheSystem();
  std::optional<tbb::global_control> threads;
  if (options.threads > 0)
    threads.emplace(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(options.threads));
  PhaseClock clock([&](const std::string& phase) {
    if (progress) progress({phase, 0.0, 1.0, 0, 0});
  });
  PreparedScene p = prepare(scene_path, options, &clock);
  BakeSummary summary;
  summary.warnings = p.scene.warnings;
  if (p.scene.lights.empty() && !p.scene.sky && !hasEmitters(p.scene))
    summary.warnings.push_back("no light in " + scene_path.filename().string() +
                               ": no punctual light, no sky and no emissive material; the lightmaps are black");

  // Spectra are read and checked before anything is solved, so bad input fails early.
  const spectral::SpectralPlan spectra = spectral::planSpectra(p.scene, options);
  spectral::applyRgbProjections(p.scene, spectra);
  const bool spectral_solve = spectra.basis.representation() != spectral::Representation::rgb;
  // The channel groups take their emission from the spectra; the sky has none yet, and carrying
  // its RGB into every group would be wrong light, so the combination is refused.
  if (spectral_solve && options.solver == SolverKind::gathering)
    throw InputError(scene_path.filename().string() + ": the gathering solver carries RGB only: bake it with "
                     "--spectral rgb, or with --solver shooting");
  if (spectral_solve && p.scene.sky)
    throw InputError(scene_path.filename().string() +
                     ": the overcast sky has no spectrum yet: bake it with --spectral rgb, or without the sky");
  if (options.mesh_cache_mib > 0.0 && options.checkpoint_interval_s <= 0.0)
    throw InputError(scene_path.filename().string() + ": mesh_cache_mib pages hierarchies out to the SQLite element "
                     "store, which checkpoints off leave in memory: set checkpoint_interval_s above 0");
  if (options.mesh_cache_mib > 0.0 && options.points_series)
    throw InputError(scene_path.filename().string() + ": points_series reads every hierarchy while the solve runs, "
                     "which mesh_cache_mib keeps out of memory: use one or the other");
  // The plan culls luminaires, so it comes before anything indexes the scene's lights.
  const size_t imported_lights = p.scene.lights.size();
  clock.start("plan");
  const BakePlan plan = planBake(p.scene, p.polygons, options, spectra);
  BakeOptions solve_options = options;
  applyPlan(plan, p.scene, solve_options);
  clock.stop();
  std::optional<spectral::SpectralScene> spectral_scene;
  if (spectral_solve) spectral_scene = spectral::spectralScene(p.scene, spectra);


  std::filesystem::create_directories(out_dir / "lightmaps");
  const CheckpointStore checkpoints = openCheckpointStore(out_dir, options, summary.warnings);
  storage::ElementStore& store = *checkpoints.store;
  ShootingSolver solver(p.scene, p.polygons, *p.visibility, store, solve_options);
  std::optional<MemoryPlan> memory;
  if (budgetBytes(options) > 0) {
    std::error_code no_size;
    const auto source_bytes = p.scene.source.empty() ? 0 : std::filesystem::file_size(p.scene.source, no_size);
    memory = planMemory(scene_path.filename().string(), options, currentRssBytes(), solver.meshBytes(),
                        glbWriterBytes(p.scene.triangles.size(), no_size ? 0 : size_t(source_bytes)));
    if (options.pagedUnderBudget()) {
      const size_t asked = options.meshCacheBytes();
      solver.setMeshCacheBytes(asked > 0 ? std::min(asked, memory->mesh) : memory->mesh);
    } else {
      solver.setMeshByteLimit(memory->mesh);
    }
  }
  std::optional<PointSeries> series;
  if (options.points_series && !points.empty()) series.emplace(out_dir / "illuminance_series.csv", points);
  const auto report_progress = [&](const ConvergencePoint& c, size_t shots) {
    // A spectral bake's answer exists only once its channel groups are solved: one final row.
    if (series && !spectral_solve) series->offer(p, solver.solution(), c.t_s, c.unshot_fraction, false);
    if (progress) progress({"solve", c.t_s, c.unshot_fraction, c.elements, shots});
  };
  // The channel groups each converge from the emission again: their own phase, not the series.
  const auto report_channel_progress = [&](const ConvergencePoint& c, size_t shots) {
    if (progress) progress({"spectral_solve", c.t_s, c.unshot_fraction, c.elements, shots});
  };
  const bool resumed = checkpoints.resumed_from_file && solver.hasCheckpoint();
  clock.start(resumed ? "solve_resumed" : "solve");
  SolveStats stats;
  if (options.solver == SolverKind::gathering) {
    try {
      stats = GatheringSolver(solver, p.polygons, options).solve(report_progress);
    } catch (const InputError& e) {
      throw InputError(scene_path.filename().string() + ": " + e.what());
    }
  } else {
    stats = solver.solve(report_progress);
  }
  clock.stop();
  std::optional<spectral::ChannelSolveStats> channels;
  if (spectral_solve) {
    clock.start("spectral_solve");
    channels = spectral::solveChannels(p.scene, p.polygons, *p.visibility, store, solve_options, *spectral_scene,
                                       solver.solution(), stats.convergence.back().t_s, report_channel_progress);
    clock.stop();
    // One series and one count: the channel solves' passes continue the luminance solve's.
    accumulateStats(stats, channels->total, 0.0, stats.convergence.empty() ? 0 : stats.convergence.back().pass);
  }
  const Solution& solution = solver.solution();
  if (series && !stats.convergence.empty())
    series->offer(p, solution, stats.convergence.back().t_s, stats.convergence.back().unshot_fraction, true);
  if (!stats.converged)
    summary.warnings.push_back("stopped by the time limit at unshot fraction " +
                               std::to_string(stats.convergence.back().unshot_fraction));
  if (stats.direct_coarsening > 1.0)
    summary.warnings.push_back("the memory budget of " + std::to_string(std::lround(options.memory_budget_mib)) +
                               " MiB made the direct light's elements " + std::to_string(std::lround(stats.direct_coarsening)) +
                               "x coarser than an unbounded bake's");
  if (stats.mesh_frozen_by_budget)
    summary.warnings.push_back("the memory budget of " + std::to_string(std::lround(options.memory_budget_mib)) +
                               " MiB stopped the mesh at " + std::to_string(stats.mesh_frozen_at_elements) +
                               " elements (its share, " + std::to_string(memory->mesh / kMiB) +
                               " MiB, was used): the lightmaps are coarser than an unbounded bake's; a larger "
                               "--memory-budget gives a finer mesh");

  clock.start("residual_estimate");
  summary.residual_estimate = estimateResidual(p.scene, p.polygons, solution, *p.visibility);
  clock.stop();

  clock.start("lightmaps");
  BakeOptions lightmap_options = options;
  if (memory) lightmap_options.lightmap_page_size = memory->page_size;
  const Atlas atlas = Atlas::build(p.polygons, solution, lightmap_options);
  const auto pages = writeLightmapPages(p.polygons, solution, atlas, out_dir);
  const GlbExportStats glb = writeLightmappedGlb(p.scene, p.polygons, solution, atlas, out_dir / "scene.glb");
  clock.stop();

  clock.start("preview");
  std::vector<ConvergenceSample> samples;
  for (const auto& c : stats.convergence) samples.push_back({c.t_s, c.residual});
  writeConvergenceSvg(samples, out_dir / "convergence.svg");
  std::optional<Camera> camera;
  if (!p.scene.cameras.empty()) camera = p.scene.cameras.front();
  const int width = 512;
  const int height = std::clamp(static_cast<int>(width / (camera ? camera->aspect : 4.0 / 3.0)), 64, 1024);
  renderPreview(p.scene, p.polygons, solution, *p.visibility, camera, width, height, out_dir / "preview.png");
  clock.stop();

  if (!points.empty()) {
    clock.start("illuminance_points");
    writeIlluminanceFile(out_dir / "illuminance.csv", points, illuminanceAt(p, solution, points));
    clock.stop();
  }

  storage::saveSnapshot(store, out_dir / "store.bin");
  store.checkpoint();
  json light_files = json::array();
  for (const auto& f : options.light_files)
    light_files.push_back({{"node", f.node}, {"file", std::filesystem::absolute(f.file).string()}});
  writeJson(out_dir / "bake.json", {{"source", std::filesystem::absolute(scene_path).string()},
                                    {"light_files", light_files},
                                    {"sky_horizontal_illuminance_lux", options.sky_horizontal_illuminance_lux},
                                    {"input_geometry", options.input_geometry == InputGeometry::polygons ? "polygons" : "triangles"},
                                    {"polygons", p.polygons.size()},
                                    {"surfaces", solution.surfaces.size()},
                                    {"receiver_quadrature", options.receiver_quadrature},
                                    {"visibility", p.visibility->report().component},
                                    {"voxel_size_m", p.visibility->report().voxel_size_m},
                                    {"basis", basisName(options.basis)}});

  summary.input_triangles = p.scene.input_triangles;
  summary.polygons = p.polygons.size();
  summary.surfaces = solution.surfaces.size();
  summary.elements = solver.meshElements();
  summary.top_level_links = stats.top_level_links;
  summary.stored_links = stats.stored_links;
  summary.stored_link_bytes = stats.stored_link_bytes;
  summary.iterations = stats.iterations;
  summary.rays_cast = p.visibility->raysCast();
  summary.unshot_fraction = stats.convergence.back().unshot_fraction;
  summary.converged = stats.converged;
  summary.spectral = spectra.reason;
  summary.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  summary.peak_rss_bytes = peakRssBytes();

  const json report = {
      {"scene", {{"file", scene_path.string()},
                 {"input_triangles", p.scene.input_triangles},
                 {"triangles", p.scene.triangles.size()},
                 {"polygons", p.polygons.size()},
                 {"surfaces", solution.surfaces.size()},
                 {"materials", p.scene.materials.size()},
                 {"lights", imported_lights},
                 {"lights_culled", plan.culled_lights.size()},
                 {"photometric_lights", [&] { size_t n = 0; for (const auto& l : p.scene.lights) n += l.type == LightType::photometric; return n; }()},
                 {"sky", p.scene.sky ? json({{"type", "cie_overcast"}, {"horizontal_illuminance_lux", p.scene.sky->horizontalIlluminance()}}) : json(nullptr)},
                 {"cameras", p.scene.cameras.size()}}},
      {"plan", withSolveNumbers(planReport(plan, p.scene, options, spectra, channels ? &*channels : nullptr), options,
                                stats, p.visibility->report())},
      {"options", {{"residual", options.residual},
                   {"time_limit_s", std::isfinite(options.time_limit_s) ? json(options.time_limit_s) : json(nullptr)},
                   {"threads", options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency())},
                   {"oracle_tolerance", options.oracle_tolerance},
                   {"min_element_size_m", solver.minElementSize()},
                   {"link_rays", options.link_rays},
                   {"mutual_link_share", options.mutual_link_share},
                   {"texel_size_m", atlas.texelSize()}}},
      {"convergence", convergenceJson(stats.convergence)},
      {"result", {{"converged", stats.converged},
                  {"resumed_from_checkpoint", resumed},
                  {"stopped_by_time_limit", stats.stopped_by_time},
                  {"shots", stats.shots},
                  {"direct_light_surface_pairs", stats.direct_light_pairs},
                  {"passes", stats.passes},
                  {"unshot_fraction", summary.unshot_fraction},
                  {"residual_estimate", summary.residual_estimate},
                  {"injected_flux_lm", stats.injected_flux_lm},
                  {"elements", summary.elements},
                  {"leaves", [&] { size_t n = 0; for (uint32_t s = 0; s < solution.surfaces.size(); ++s) n += solution.leafCount(s); return n; }()},
                  {"solver", solverName(options)},
                  {"iterations", stats.iterations},
                  {"links", linkPolicyName(options)},
                  {"top_level_links", stats.top_level_links},
                  {"stored_links", stats.stored_links},
                  {"stored_link_bytes", stats.stored_link_bytes},
                  {"reused_shots", stats.reused_shots},
                  {"refined_interactions", stats.refined_interactions},
                  {"refined_interactions_discarded", discardedInteractions(options, stats)},
                  {"rays_cast", summary.rays_cast},
                  {"max_form_factor_sum", stats.max_form_factor_sum},
                  {"max_raw_form_factor_sum", stats.max_raw_form_factor_sum},
                  {"closed_shots", stats.closed_shots},
                  {"max_closure_deficit", stats.max_closure_deficit},
                  {"max_raw_form_factor_polygon", solution.surfaces.empty() ? 0 : solution.surfaces[stats.max_form_factor_surface].polygon},
                  {"max_power_created_lm", stats.max_power_created_lm}}},
      {"lightmaps", {{"pages", pages},
                     {"page_size", atlas.pageSize()},
                     {"texel_size_m", atlas.texelSize()},
                     {"texels", atlas.texelCount()},
                     {"glb_primitives", glb.primitives},
                     {"glb_back_faces", glb.back_faces}}},
      {"memory", {{"peak_rss_bytes", summary.peak_rss_bytes},
                  {"store_bytes", store.byteCount()},
                  {"budget", memory ? memoryPlanJson(*memory, stats, solver.meshBytes()) : json(nullptr)},
                  {"mesh_cache", solver.paged() ? meshCacheJson(solver.meshCacheBytes(), solver.pagerCounters(), solver.outputCacheCounters()) : json(nullptr)}}},
      {"timings", clock.phases()},
      {"wall_s", summary.wall_s},
      {"warnings", summary.warnings},
  };
  writeJson(out_dir / "report.json", report);
  return summary;
}

bool isBakeStateFile(std::string_view name) {
  return name == "resume.json" || name == "resume.json.tmp" || name.starts_with("checkpoint.sqlite");
}

std::vector<double> illuminanceFromBake(const std::filesystem::path& bake_dir,
                                        const std::vector<IlluminancePoint>& points, GatherScope scope) {
  const auto bake_file = bake_dir / "bake.json";
  std::ifstream in(bake_file);
  if (!in) throw InputError(bake_file.string() + ": not a bake directory (bake.json missing)");
  json meta;
  try {
    in >> meta;
  } catch (const json::exception& e) {
    throw InputError(bake_file.string() + ": " + e.what());
  }
  const std::filesystem::path source = meta.value("source", std::string());
  // The lights and the sky the bake was given come back with it.
  BakeOptions lighting;
  try {
    for (const auto& f : meta.value("light_files", json::array()))
      lighting.light_files.push_back({f.at("node").get<std::string>(), f.at("file").get<std::string>()});
    lighting.sky_horizontal_illuminance_lux = meta.value("sky_horizontal_illuminance_lux", 0.0);
    if (meta.value("input_geometry", std::string("polygons")) == "triangles")
      lighting.input_geometry = InputGeometry::triangles;
    // The points are read with the visibility the bake used (bakes before it was recorded: embree).
    const std::string visibility = meta.value("visibility", std::string("embree"));
    if (visibility == "voxel") lighting.visibility = VisibilityKind::voxel;
    else if (visibility == "hybrid") lighting.visibility = VisibilityKind::hybrid;
    else if (visibility != "embree") throw InputError(bake_file.string() + ": visibility: unknown component '" + visibility + "'");
    lighting.voxel_size = meta.value("voxel_size_m", 0.0);
  } catch (const json::exception& e) {
    throw InputError(bake_file.string() + ": light_files: " + e.what());
  }
  PreparedScene p = prepare(source, lighting, nullptr);
  if (p.polygons.size() != meta.value("polygons", size_t{0}))
    throw InputError(source.string() + ": the scene has changed since it was baked into " + bake_dir.string());
  storage::MemoryStore store;
  try {
    storage::loadSnapshot(store, bake_dir / "store.bin");
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  BakeOptions options;
  options.receiver_quadrature = meta.value("receiver_quadrature", options.receiver_quadrature);
  // The store's records are in the bake's basis; a bake from before the bases is Haar.
  const std::string basis = meta.value("basis", std::string("haar"));
  const auto kind = basisFromName(basis);
  if (!kind) throw InputError(bake_file.string() + ": basis: unknown basis '" + basis + "'");
  options.basis = *kind;
  ShootingSolver solver(p.scene, p.polygons, *p.visibility, store, options);
  solver.loadHierarchies();
  return illuminanceAt(p, solver.solution(), points, scope);
}

}  // namespace rad
