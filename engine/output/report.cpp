#include "engine/output/report.h"

#include "engine/core/memory.h"
#include "engine/mesh/basis.h"
#include "engine/output/texel_density.h"

#include <cmath>
#include <fstream>
#include <map>
#include <stdexcept>
#include <thread>

namespace rad {
namespace {

using nlohmann::json;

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

// What the solve did with the light still unshot when it stopped (solver/unshot_light.h).
json unshotLightJson(const BakeOptions& o, const SolveStats& stats) {
  if (o.solver != SolverKind::shooting) return {{"method", "not applicable (gathering solves to its residual)"}};
  const char* method = stats.tail_extrapolated ? "geometric tail" : stats.ambient_applied ? "ambient" : "ignored";
  return {{"method", method},
          {"unshot_at_stop_lm", stats.unshot_at_stop_lm},
          {"unshot_share_of_injected", stats.injected_flux_lm > 0.0 ? stats.unshot_at_stop_lm / stats.injected_flux_lm : 0.0},
          {"ambient_flux_lm", stats.ambient_flux_lm},
          {"ambient_share_of_interreflected", stats.ambient_scale},
          {"tail_sweeps", stats.tail_sweeps},
          {"tail_change", stats.tail_change}};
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

// The shooting solve's paged working set: how well it held the hierarchies each shot needed,
// and how the outputs read them back afterwards (through a cache of the same limit).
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

std::vector<std::string> lightmapPageUris(const std::vector<LightmapPageFiles>& pages) {
  std::vector<std::string> uris;
  for (const LightmapPageFiles& p : pages) uris.push_back(p.hdr);
  return uris;
}

// The 8-bit copies: RGBM PNG and its range per page (and the checker, when written).
json encodedPagesJson(const std::vector<LightmapPageFiles>& pages) {
  json out = json::array();
  for (const LightmapPageFiles& p : pages) {
    json entry = {{"uri", p.encoded}, {"encoding", "RGBM"}, {"range", p.range}};
    if (!p.checker.empty()) entry["checker"] = p.checker;
    if (!p.direction.empty()) entry["direction"] = {{"hdr", p.direction_hdr}, {"png", p.direction}};
    out.push_back(std::move(entry));
  }
  return out;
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

json previewJson(const PreviewView& v) {
  const auto vec = [](const Vec3& x) { return json::array({x.x, x.y, x.z}); };
  return {{"file", "preview.png"},
          {"width", v.width},
          {"height", v.height},
          {"camera", {{"position", vec(v.camera.position)}, {"forward", vec(v.camera.forward)},
                      {"up", vec(v.camera.up)}, {"yfov", v.camera.yfov}}},
          {"exposure", v.exposure}};
}

}  // namespace

void addSolveWarnings(std::vector<std::string>& warnings, const SolveStats& stats, const BakeOptions& options,
                      const std::optional<MemoryPlan>& memory) {
  if (!stats.converged)
    warnings.push_back("stopped by the time limit at unshot fraction " +
                       std::to_string(stats.convergence.back().unshot_fraction));
  if (stats.direct_coarsening > 1.0)
    warnings.push_back("the memory budget of " + std::to_string(std::lround(options.memory_budget_mib)) +
                       " MiB made the direct light's elements " + std::to_string(std::lround(stats.direct_coarsening)) +
                       "x coarser than an unbounded bake's");
  if (stats.mesh_frozen_by_budget)
    warnings.push_back("the memory budget of " + std::to_string(std::lround(options.memory_budget_mib)) +
                       " MiB stopped the mesh at " + std::to_string(stats.mesh_frozen_at_elements) +
                       " elements (its share, " + std::to_string(memory->mesh / kMiB) +
                       " MiB, was used): the lightmaps are coarser than an unbounded bake's; a larger "
                       "--memory-budget gives a finer mesh");
}

void summarize(const BakeRun& run, std::chrono::steady_clock::time_point t0, BakeSummary& summary) {
  const Solution& solution = run.solver.solution();
  const SolveStats& stats = run.stats;
  summary.input_triangles = run.scene.input_triangles;
  summary.polygons = run.polygons.size();
  summary.surfaces = solution.surfaces.size();
  summary.elements = run.solver.meshElements();
  summary.top_level_links = stats.top_level_links;
  summary.stored_links = stats.stored_links;
  summary.stored_link_bytes = stats.stored_link_bytes;
  summary.iterations = stats.iterations;
  summary.rays_cast = run.visibility.raysCast();
  summary.unshot_fraction = stats.convergence.back().unshot_fraction;
  summary.converged = stats.converged;
  summary.spectral = run.plan.spectra.reason;
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary.peak_rss_bytes = peakRssBytes();
}

json reportJson(const BakeRun& run, const BakeSummary& summary) {
  const Scene& scene = run.scene;
  const Solution& solution = run.solver.solution();
  const BakeOptions& options = run.options;
  const SolveStats& stats = run.stats;
  const Solver& solver = run.solver;
  const Atlas& atlas = run.atlas;
  const std::optional<MemoryPlan>& memory = run.plan.memory;
  return {
      {"scene", {{"file", run.options.confined_paths ? run.scene_path.filename().string() : run.scene_path.string()},
                 {"input_triangles", scene.input_triangles},
                 {"triangles", scene.triangles.size()},
                 {"polygons", run.polygons.size()},
                 {"surfaces", solution.surfaces.size()},
                 {"materials", scene.materials.size()},
                 {"lights", run.plan.imported_lights},
                 {"lights_culled", run.plan.bake.culled_lights.size()},
                 {"photometric_lights", [&] { size_t n = 0; for (const auto& l : scene.lights) n += l.type == LightType::photometric; return n; }()},
                 {"sky", scene.sky ? json({{"type", "cie_overcast"}, {"horizontal_illuminance_lux", scene.sky->horizontalIlluminance()}}) : json(nullptr)},
                 {"cameras", scene.cameras.size()}}},
      {"plan", withSolveNumbers(planReport(run.plan.bake, scene, options, run.plan.spectra, run.channels), options,
                                stats, run.visibility.report())},
      {"options", {{"residual", residualOf(options)},
                   {"time_limit_s", std::isfinite(options.time_limit_s) ? json(options.time_limit_s) : json(nullptr)},
                   {"threads", options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency())},
                   {"oracle_tolerance", options.oracle_tolerance},
                   {"min_element_size_m", solver.minElementSize()},
                   {"link_rays", options.link_rays},
                   {"mutual_link_share", options.mutual_link_share},
                   {"texel_size_m", atlas.texelSize()}}},
      {"convergence", convergenceJson(stats.convergence)},
      {"result", {{"converged", stats.converged},
                  {"resumed_from_checkpoint", run.resumed},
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
                  {"closure_loss_share", stats.enclosed_shot_lm > 0.0 ? stats.enclosed_lost_lm / stats.enclosed_shot_lm : 0.0},
                  {"max_raw_form_factor_polygon", solution.surfaces.empty() ? 0 : solution.surfaces[stats.max_form_factor_surface].polygon},
                  {"max_power_created_lm", stats.max_power_created_lm},
                  {"unshot_light", unshotLightJson(options, stats)}}},
      {"lightmaps", {{"pages", lightmapPageUris(run.pages)},
                     {"encoded_pages", encodedPagesJson(run.pages)},
                     {"page_size", atlas.pageSize()},
                     {"texel_size_m", atlas.texelSize()},
                     {"texel_density", densityJson(densityByRegion(atlas, run.polygons, solution, scene.regions, options))},
                     {"texels", atlas.texelCount()},
                     {"glb_primitives", run.glb.primitives},
                     {"glb_back_faces", run.glb.back_faces}}},
      {"preview", previewJson(run.preview)},
      {"memory", {{"peak_rss_bytes", summary.peak_rss_bytes},
                  {"store_bytes", run.store.byteCount()},
                  {"budget", memory ? memoryPlanJson(*memory, stats, solver.meshBytes()) : json(nullptr)},
                  {"mesh_cache", solver.paged() ? meshCacheJson(solver.meshCacheBytes(), solver.pagerCounters(), solver.outputCacheCounters()) : json(nullptr)}}},
      {"timings", run.clock.phases()},
      {"wall_s", summary.wall_s},
      {"warnings", summary.warnings},
  };
}

void writeJson(const std::filesystem::path& path, const json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace rad
