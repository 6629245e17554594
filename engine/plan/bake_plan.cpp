#include "engine/plan/bake_plan.h"

#include "engine/components.h"
#include "engine/scene/luminaire.h"
#include "engine/mesh/basis.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace rad {
namespace {

using nlohmann::json;

bool hasEmitters(const Scene& scene) {
  return std::any_of(scene.materials.begin(), scene.materials.end(),
                     [](const Material& m) { return luminance(m.luminance) > 0.0; });
}

bool reflectsAnything(const Scene& scene) {
  return std::any_of(scene.materials.begin(), scene.materials.end(), [](const Material& m) {
    return m.reflectance.r > 0.0 || m.reflectance.g > 0.0 || m.reflectance.b > 0.0;
  });
}

std::string quotedList(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& name : names) out += (out.empty() ? "'" : ", '") + name + "'";
  return out;
}

void planInterreflection(const Scene& scene, BakePlan& plan) {
  if (reflectsAnything(scene)) return;
  if (hasEmitters(scene)) {
    // Emitters still shoot once (that is their direct light); receivers reflect nothing back.
    plan.left_out.push_back({"interreflection", "every reflectance is zero: light is shot from the emitters once, "
                                                "and no receiver reflects any of it"});
    return;
  }
  plan.interreflection = false;
  plan.left_out.push_back({"interreflection phase (shooting)",
                           "every reflectance is zero and no material emits: after the direct pass nothing is "
                           "left to shoot"});
}

void planLights(const Scene& scene, const std::vector<Polygon>& polygons, BakePlan& plan) {
  if (scene.lights.empty()) plan.left_out.push_back({"direct pass", "the scene has no punctual lights"});
  for (const auto& light : scene.lights)
    if (!lightReachesAnySurface(light, scene, polygons)) plan.culled_lights.push_back(light.name);
  if (!plan.culled_lights.empty())
    plan.left_out.push_back({"luminaires " + quotedList(plan.culled_lights),
                             "they reach no surface: every surface faces away from them or lies beyond their "
                             "range or outside their cone; culled before the direct pass"});
}

void planLightmaps(const Scene& scene, const std::vector<Polygon>& polygons, BakePlan& plan) {
  std::set<std::string> nodes;
  for (uint32_t p = 0; p < polygons.size(); ++p) {
    const Region& region = scene.regions.at(polygons[p].region);
    if (region.bake) continue;
    plan.unbaked_polygons.push_back(p);
    nodes.insert(region.node);
  }
  if (plan.unbaked_polygons.empty()) return;
  plan.left_out.push_back({"lightmaps of " + std::to_string(plan.unbaked_polygons.size()) + " polygons under " +
                               quotedList({nodes.begin(), nodes.end()}),
                           "their glTF node extras say \"bake\": false: they take part in the solve but get no "
                           "lightmap chart, and the exported glb leaves them without lightmap UVs"});
}

void planSidesAndSources(const Scene& scene, const std::vector<Polygon>& polygons, const BakeOptions& options,
                         const spectral::SpectralPlan& spectra, BakePlan& plan) {
  if (!scene.sky) plan.left_out.push_back({"sky", "no sky in the job spec"});
  if (!hasEmitters(scene)) plan.left_out.push_back({"emission from surfaces", "no material emits"});
  const size_t single_sided = static_cast<size_t>(std::count_if(
      polygons.begin(), polygons.end(), [&](const Polygon& p) { return !scene.materials[p.material].double_sided; }));
  if (single_sided > 0)
    plan.left_out.push_back({"back sides of " + std::to_string(single_sided) + " single-sided polygons",
                             "their material is not doubleSided: the back blocks light and receives none"});
  if (spectra.basis.representation() != spectral::Representation::bands)
    plan.left_out.push_back({"many-band spectra", spectra.reason});
  if (!plan.voxel_grid)
    plan.left_out.push_back({"voxel grid", "visibility '" + std::string(selectedComponent(options, "visibility")) +
                                               "' casts exact rays; no component reads the OpenVDB grid (OpenVDB not loaded)"});
}

// ---- the report -----------------------------------------------------------------------------

json spectralPlanJson(const spectral::SpectralPlan& plan, const spectral::ChannelSolveStats* channels) {
  json inputs = json::array();
  for (const auto& in : plan.inputs)
    inputs.push_back({{"spectrum", in.assignment.key()},
                      // By name, as a report lists its inputs (a job's full path is the server's).
                      {"file", in.assignment.file.filename().string()},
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

// What each implemented name does, for readers of the report.
std::string howOf(std::string_view kind, std::string_view name) {
  struct How {
    std::string_view kind, name, how;
  };
  static constexpr std::array kHow{
      How{"basis", "haar", "haar (M1): one constant function per element"},
      How{"basis", "linear", "linear (M2): four bilinear Legendre functions per element"},
      How{"basis", "quadratic", "quadratic (M3): nine biquadratic Legendre functions per element"},
      How{"visibility", "embree", "embree (shadow rays per quadrature pair)"},
      How{"links", "none", "nothing kept: a surface casts rays to find what it sees at every shot"},
      How{"links", "top", "top-level links only; refined interactions recomputed and discarded"},
      How{"links", "all",
          "top-level links, and each surface's refined interactions kept after its first shot of a pass and "
          "reused when it shoots again (no rays, no form factors)"},
      How{"solver", "shooting", "progressive shooting (Southwell)"},
      How{"solver", "gathering",
          "hierarchical gathering (Gauss-Seidel) over stored links refined by the oracle, weighted by each "
          "source's radiosity; rounds of refinement and sweeps until a round grows the mesh by < 1%"},
      How{"input_geometry", "polygons",
          "complex planar polygons (concave, with holes) merged from coplanar triangles of one material and region"},
      How{"input_geometry", "triangles", "triangles, each its own polygon (no merging)"},
      How{"oracle", "transfer_error",
          "refine an interaction while its estimated transfer error exceeds tolerance x the injected power"},
  };
  for (const auto& h : kHow)
    if (h.kind == kind && h.name == name) return std::string(h.how);
  return std::string(name);
}

json componentJson(const BakeOptions& options, std::string_view kind) {
  const std::string_view name = selectedComponent(options, kind);
  json parameters = json::object();
  for (const auto& p : componentParameters(kind, name)) {
    const double value = numberOption(options, p.option);
    json& out = parameters[std::string(p.name)];
    if (!std::isfinite(value)) out = nullptr;  // no limit
    else if (isWholeNumberOption(p.option)) out = static_cast<int64_t>(value);
    else out = value;
  }
  return {{"type", name}, {"parameters", parameters}, {"how", howOf(kind, name)}};
}

json regionsJson(const Scene& scene) {
  json regions = json::array();
  for (size_t r = 1; r < scene.regions.size(); ++r) {
    const Region& region = scene.regions[r];
    regions.push_back({{"node", region.node},
                       {"tolerance", region.tolerance ? json(*region.tolerance) : json(nullptr)},
                       {"basis", region.basis ? json(basisName(*region.basis)) : json(nullptr)},
                       {"bake", region.bake}});
  }
  return regions;
}

}  // namespace

bool needsVoxelGrid(const BakeOptions& options) {
  return options.visibility == VisibilityKind::voxel || options.visibility == VisibilityKind::hybrid;
}

bool lightReachesAnySurface(const PunctualLight& light, const Scene& scene, const std::vector<Polygon>& polygons) {
  return std::any_of(polygons.begin(), polygons.end(), [&](const Polygon& p) {
    return lightCanReachSide(light, p.frame, p.normal) ||
           (scene.materials[p.material].double_sided && lightCanReachSide(light, p.frame, -p.normal));
  });
}

BakePlan planBake(const Scene& scene, const std::vector<Polygon>& polygons, const BakeOptions& options,
                  const spectral::SpectralPlan& spectra) {
  BakePlan plan;
  plan.voxel_grid = needsVoxelGrid(options);
  planInterreflection(scene, plan);
  planLights(scene, polygons, plan);
  planLightmaps(scene, polygons, plan);
  planSidesAndSources(scene, polygons, options, spectra, plan);
  return plan;
}

void applyPlan(const BakePlan& plan, Scene& scene, BakeOptions& options) {
  std::erase_if(scene.lights, [&](const PunctualLight& light) {
    return std::find(plan.culled_lights.begin(), plan.culled_lights.end(), light.name) != plan.culled_lights.end();
  });
  options.interreflection = options.interreflection && plan.interreflection;
}

json planReport(const BakePlan& plan, const Scene& scene, const BakeOptions& options,
                const spectral::SpectralPlan& spectra, const spectral::ChannelSolveStats* channels) {
  json chosen = {
      {"kernel", "Galerkin: Gauss-Legendre " + std::to_string(options.receiver_quadrature) + "x" +
                     std::to_string(options.receiver_quadrature) +
                     " on the receiver, Lambert closed form on the emitter element"},
      {"spectral", spectralPlanJson(spectra, channels)},
      {"element_store", options.checkpoint_interval_s > 0.0
                            ? "SQLite file checkpoint.sqlite (WAL), the solver's state committed every " +
                                  std::to_string(options.checkpoint_interval_s) + " s; `radiosity resume` continues it"
                                  + (options.mesh_cache_mib > 0.0
                                         ? "; the solve's hierarchies paged out to it beyond " +
                                               std::to_string(options.mesh_cache_mib) + " MiB in memory"
                                         : options.pagedUnderBudget()
                                               ? "; the solve's hierarchies paged out to it beyond the memory budget's mesh share"
                                               : std::string())
                            : "in memory (checkpoints off)"},
      {"interreflection", plan.interreflection},
      {"voxel_grid", plan.voxel_grid},
      {"regions", regionsJson(scene)},
  };
  for (const auto kind : componentKinds())
    if (kind != "spectral") chosen[std::string(kind)] = componentJson(options, kind);
  chosen["spectral"]["parameters"] = componentJson(options, "spectral")["parameters"];
  size_t photometric = 0;
  for (const auto& l : scene.lights) photometric += l.type == LightType::photometric ? 1 : 0;
  chosen["direct"] = "per receiver quadrature point with shadow rays, projected with the oracle; " +
                     std::to_string(scene.lights.size()) + " lights (" + std::to_string(photometric) +
                     " photometric: IES/EULUMDAT distributions, bilinear in both angles), culled per surface by "
                     "facing, range and lit cone";
  if (scene.sky) {
    const int n = scene.sky->samples_per_axis;
    chosen["sky"] = "CIE standard overcast sky, E_h " + std::to_string(scene.sky->horizontalIlluminance()) +
                    " lx (L_z " + std::to_string(scene.sky->zenith_luminance) + " cd/m2), " + std::to_string(n * n) +
                    " stratified cosine-weighted occlusion rays per receiver point";
  }
  json left_out = json::array();
  for (const auto& o : plan.left_out) left_out.push_back({{"what", o.what}, {"reason", o.reason}});
  return {{"chosen", chosen}, {"left_out", left_out}};
}

}  // namespace rad
