#include "engine/bake.h"

#include "engine/core/memory.h"
#include "engine/lightmap/atlas.h"
#include "engine/lightmap/exr_pages.h"
#include "engine/lightmap/gltf_export.h"
#include "engine/output/convergence_svg.h"
#include "engine/output/preview.h"
#include "engine/scene/gltf_import.h"
#include "engine/scene/luminaire.h"
#include "engine/scene/polygon.h"
#include "engine/solver/shooting_solver.h"
#include "engine/spectral/channel_solve.h"
#include "engine/spectral/spectral_plan.h"
#include "engine/visibility/embree_scene.h"
#include "storage/memory_store.h"
#include "storage/snapshot.h"

#include <nlohmann/json.hpp>
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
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
  std::unique_ptr<EmbreeScene> visibility;
};

PreparedScene prepare(const std::filesystem::path& path, const BakeOptions& options, PhaseClock* clock) {
  PreparedScene p;
  if (clock) clock->start("import");
  p.scene = loadGltf(path);
  attachLightFiles(p.scene, options.light_files);
  if (options.sky_horizontal_illuminance_lux > 0.0) p.scene.sky = overcastSky(options.sky_horizontal_illuminance_lux);
  if (clock) clock->stop();
  if (clock) clock->start("merge");
  p.polygons = mergeCoplanarTriangles(p.scene);
  if (clock) clock->stop();
  if (clock) clock->start("visibility_build");
  p.visibility = std::make_unique<EmbreeScene>(p.scene, p.polygons);
  if (clock) clock->stop();
  return p;
}

bool hasEmitters(const Scene& scene) {
  for (const auto& m : scene.materials)
    if (luminance(m.luminance) > 0.0) return true;
  return false;
}

json spectralPlanJson(const spectral::SpectralPlan& plan, const spectral::ChannelSolveStats* channels) {
  json inputs = json::array();
  for (const auto& in : plan.inputs)
    inputs.push_back({{"spectrum", in.assignment.key()},
                      {"file", in.assignment.file.string()},
                      {"column", in.assignment.column},
                      {"four_sample_luminance_error", in.four_sample.luminance},
                      {"four_sample_xyz_error", in.four_sample.xyz},
                      {"four_sample_reflected_luminance_error", in.four_sample_reflected},
                      {"four_sample_reflected_light", in.reflected_light},
                      {"bands_luminance_error", in.bands.luminance},
                      {"bands_xyz_error", in.bands.xyz}});
  json out = {{"representation", plan.basis.name()},
              {"basis", plan.basis.describe()},
              {"channels", plan.basis.channels()},
              {"reason", plan.reason},
              {"four_sample_threshold", spectral::kFourSampleThreshold},
              {"inputs", inputs}};
  if (channels)
    out["solves"] = {{"luminance_solve", "RGB projection of the scene: refines the mesh and finds the links"},
                     {"channel_group_solves", channels->group_solves},
                     {"channel_groups_without_light", channels->groups_skipped},
                     {"how", "three channels per solve on the frozen mesh of the luminance solve; "
                             "lightmaps are the Rec.709 sum over the channels"}};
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

json componentPlan(const PreparedScene& p, const BakeOptions& o, const Solution& solution,
                   const spectral::SpectralPlan& spectra, const spectral::ChannelSolveStats* channels) {
  json chosen = {
      {"input_geometry", "complex planar polygons merged from coplanar triangles"},
      {"basis", basisPlanJson(o)},
      {"kernel", "Galerkin: Gauss-Legendre " + std::to_string(basisQuadratureOrder(o.basis, o.receiver_quadrature)) + "x" +
                     std::to_string(basisQuadratureOrder(o.basis, o.receiver_quadrature)) +
                     " on the receiver, Lambert closed form on the emitter element" +
                     (o.basis == BasisKind::haar ? std::string()
                                                 : " (on each of its Gauss sub-cells where its radiosity varies)")},
      {"visibility", "embree (shadow rays per quadrature pair)"},
      {"solver", "progressive shooting (Southwell)"},
      {"links", "top-level links only; refined interactions recomputed and discarded"},
      {"spectral", spectralPlanJson(spectra, channels)},
      {"element_store", "in-memory"},
  };
  size_t photometric = 0;
  for (const auto& l : p.scene.lights) photometric += l.type == LightType::photometric ? 1 : 0;
  chosen["direct"] = "per receiver quadrature point with shadow rays, projected with the oracle; " +
                     std::to_string(p.scene.lights.size()) + " lights (" + std::to_string(photometric) +
                     " photometric: IES/EULUMDAT distributions, bilinear in both angles), culled per surface by facing, range and lit cone";
  json left_out = json::array();
  if (p.scene.sky) {
    const int n = p.scene.sky->samples_per_axis;
    chosen["sky"] = "CIE standard overcast sky, E_h " + std::to_string(p.scene.sky->horizontalIlluminance()) +
                    " lx (L_z " + std::to_string(p.scene.sky->zenith_luminance) + " cd/m2), " + std::to_string(n * n) +
                    " stratified cosine-weighted occlusion rays per receiver point";
  } else {
    left_out.push_back({{"what", "sky"}, {"reason", "no sky in the job spec"}});
  }
  if (p.scene.lights.empty())
    left_out.push_back({{"what", "direct pass"}, {"reason", "the scene has no punctual lights"}});
  if (!hasEmitters(p.scene))
    left_out.push_back({{"what", "emission from surfaces"}, {"reason", "no material emits"}});
  size_t single_sided = 0;
  for (const auto& sides : solution.surface_of) single_sided += sides[1] < 0 ? 1 : 0;
  if (single_sided > 0)
    left_out.push_back({{"what", "back sides of " + std::to_string(single_sided) + " single-sided polygons"},
                        {"reason", "their material is not doubleSided: the back blocks light and receives none"}});
  if (spectra.basis.representation() != spectral::Representation::bands)
    left_out.push_back({{"what", "many-band spectra"}, {"reason", spectra.reason}});
  return {{"chosen", chosen}, {"left_out", left_out}};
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
                                  const std::vector<IlluminancePoint>& points) {
  std::vector<double> lux;
  lux.reserve(points.size());
  for (const auto& q : points)
    lux.push_back(luminance(gatherIrradiance(p.scene, p.polygons, solution, *p.visibility,
                                             q.position, glm::normalize(q.normal))));
  return lux;
}

void writeIlluminanceFile(const std::filesystem::path& path, const std::vector<IlluminancePoint>& points,
                          const std::vector<double>& lux) {
  std::ofstream out(path);
  writeIlluminanceCsv(out, points, lux);
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace

BakeSummary bake(const std::filesystem::path& scene_path, const std::filesystem::path& out_dir,
                 const BakeOptions& options, const std::vector<IlluminancePoint>& points,
                 const ProgressCallback& progress) {
  const auto t0 = Clock::now();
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
  if (spectral_solve && p.scene.sky)
    throw InputError(scene_path.filename().string() +
                     ": the overcast sky has no spectrum yet: bake it with --spectral rgb, or without the sky");
  std::optional<spectral::SpectralScene> spectral_scene;
  if (spectral_solve) spectral_scene = spectral::spectralScene(p.scene, spectra);

  std::filesystem::create_directories(out_dir / "lightmaps");
  storage::MemoryStore store;
  ShootingSolver solver(p.scene, p.polygons, *p.visibility, store, options);
  const auto report_progress = [&](const ConvergencePoint& c, size_t shots) {
    if (progress) progress({"solve", c.t_s, c.unshot_fraction, c.elements, shots});
  };
  // The channel groups each converge from the emission again: their own phase, not the series.
  const auto report_channel_progress = [&](const ConvergencePoint& c, size_t shots) {
    if (progress) progress({"spectral_solve", c.t_s, c.unshot_fraction, c.elements, shots});
  };
  clock.start("solve");
  SolveStats stats = solver.solve(report_progress);
  clock.stop();
  std::optional<spectral::ChannelSolveStats> channels;
  if (spectral_solve) {
    clock.start("spectral_solve");
    channels = spectral::solveChannels(p.scene, p.polygons, *p.visibility, store, options, *spectral_scene,
                                       solver.solution(), stats.convergence.back().t_s, report_channel_progress);
    clock.stop();
    // One series and one count: the channel solves' passes continue the luminance solve's.
    accumulateStats(stats, channels->total, 0.0, stats.convergence.empty() ? 0 : stats.convergence.back().pass);
  }
  const Solution& solution = solver.solution();
  if (!stats.converged)
    summary.warnings.push_back("stopped by the time limit at unshot fraction " +
                               std::to_string(stats.convergence.back().unshot_fraction));

  clock.start("residual_estimate");
  summary.residual_estimate = estimateResidual(p.scene, p.polygons, solution, *p.visibility);
  clock.stop();

  clock.start("lightmaps");
  const Atlas atlas = Atlas::build(p.polygons, solution, options);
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
  json light_files = json::array();
  for (const auto& f : options.light_files)
    light_files.push_back({{"node", f.node}, {"file", std::filesystem::absolute(f.file).string()}});
  writeJson(out_dir / "bake.json", {{"source", std::filesystem::absolute(scene_path).string()},
                                    {"light_files", light_files},
                                    {"sky_horizontal_illuminance_lux", options.sky_horizontal_illuminance_lux},
                                    {"polygons", p.polygons.size()},
                                    {"surfaces", solution.surfaces.size()},
                                    {"receiver_quadrature", options.receiver_quadrature},
                                    {"basis", basisName(options.basis)}});

  summary.input_triangles = p.scene.input_triangles;
  summary.polygons = p.polygons.size();
  summary.surfaces = solution.surfaces.size();
  summary.elements = elementCount(solution);
  summary.top_level_links = stats.top_level_links;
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
                 {"lights", p.scene.lights.size()},
                 {"photometric_lights", [&] { size_t n = 0; for (const auto& l : p.scene.lights) n += l.type == LightType::photometric; return n; }()},
                 {"sky", p.scene.sky ? json({{"type", "cie_overcast"}, {"horizontal_illuminance_lux", p.scene.sky->horizontalIlluminance()}}) : json(nullptr)},
                 {"cameras", p.scene.cameras.size()}}},
      {"plan", componentPlan(p, options, solution, spectra, channels ? &*channels : nullptr)},
      {"options", {{"residual", options.residual},
                   {"time_limit_s", std::isfinite(options.time_limit_s) ? json(options.time_limit_s) : json(nullptr)},
                   {"threads", options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency())},
                   {"oracle_tolerance", options.oracle_tolerance},
                   {"min_element_size_m", solver.minElementSize()},
                   {"link_rays", options.link_rays},
                   {"texel_size_m", atlas.texelSize()}}},
      {"convergence", convergenceJson(stats.convergence)},
      {"result", {{"converged", stats.converged},
                  {"stopped_by_time_limit", stats.stopped_by_time},
                  {"shots", stats.shots},
                  {"direct_light_surface_pairs", stats.direct_light_pairs},
                  {"passes", stats.passes},
                  {"unshot_fraction", summary.unshot_fraction},
                  {"residual_estimate", summary.residual_estimate},
                  {"injected_flux_lm", stats.injected_flux_lm},
                  {"elements", summary.elements},
                  {"leaves", [&] { size_t n = 0; for (const auto& h : solution.hierarchies) n += h.leafCount(); return n; }()},
                  {"top_level_links", stats.top_level_links},
                  {"refined_interactions_discarded", stats.refined_interactions},
                  {"rays_cast", summary.rays_cast},
                  {"max_form_factor_sum", stats.max_form_factor_sum},
                  {"max_raw_form_factor_sum", stats.max_raw_form_factor_sum},
                  {"max_raw_form_factor_polygon", solution.surfaces.empty() ? 0 : solution.surfaces[stats.max_form_factor_surface].polygon},
                  {"max_power_created_lm", stats.max_power_created_lm}}},
      {"lightmaps", {{"pages", pages},
                     {"page_size", atlas.pageSize()},
                     {"texel_size_m", atlas.texelSize()},
                     {"texels", atlas.texelCount()},
                     {"glb_primitives", glb.primitives},
                     {"glb_back_faces", glb.back_faces}}},
      {"memory", {{"peak_rss_bytes", summary.peak_rss_bytes}, {"store_bytes", store.byteCount()}}},
      {"timings", clock.phases()},
      {"wall_s", summary.wall_s},
      {"warnings", summary.warnings},
  };
  writeJson(out_dir / "report.json", report);
  return summary;
}

std::vector<double> illuminanceFromBake(const std::filesystem::path& bake_dir,
                                        const std::vector<IlluminancePoint>& points) {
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
  return illuminanceAt(p, solver.solution(), points);
}

}  // namespace rad
