#pragma once
// The engine's plain options struct. jobs/ and the CLI fill it; the engine never parses JSON.
#include "engine/lighting/lighting_options.h"
#include "engine/scene/light_group_options.h"

#include <cstddef>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace rad {

// A photometric file for the glTF nodes of that name (`--light NODE=FILE`, the job spec's
// "lights"), for scenes exported without EXT_lights_ies.
struct LightFile {
  std::string node;
  std::filesystem::path file;  // .ies or .ldt
};

// The components of a bake. Each value is a named choice of the job spec;
// engine/components.cpp lists the names a build accepts and their parameters.
enum class BasisKind { haar, linear, quadratic };       // M1 (1 function), M2 (4), M3 (9)
enum class VisibilityKind { embree, voxel, hybrid };     // exact rays, OpenVDB grid, both
enum class LinkPolicy { none, top, all };                // links kept between shots
enum class SolverKind { shooting, gathering };           // Southwell, Gauss–Seidel
enum class OracleKind { transfer_error };                // refine on estimated transfer error
enum class SpectralChoice { automatic, rgb, four_sample, bands };

// `--spectrum material:NAME=FILE[#COLUMN]` or `light:NAME=...`: NAME is a glTF material's name, or
// a light's name (KHR_lights_punctual) or an emissive material's name. COLUMN picks one value
// column of a file that has several.
struct SpectrumAssignment {
  enum class Target { material, light };
  Target target = Target::material;
  std::string name;
  std::filesystem::path file;
  std::string column;
  std::string key() const { return (target == Target::material ? "material:" : "light:") + name; }
};

// How the input triangles become the surfaces the solver meshes: merged into complex planar
// polygons (concave, with holes), or each triangle on its own.
enum class InputGeometry { polygons, triangles };
// What a lightmap texel holds (output/texel_irradiance.h): the light gathered at the texel, or
// the element function evaluated there.
enum class TexelMethod { gathered, element };
// What a shooting solve does with the light still unshot when it stops: where rounds keep most
// of it, sweeps and the series extrapolated (solver/geometric_tail.h), and else, as `ambient`, its
// estimated further bounces added as an ambient term (solver/unshot_light.h); or leaves it out.
enum class UnshotLight { geometric_tail, ambient, ignored };
// Whether the light left unshot is accounted for (not left out).
inline bool estimatesUnshotLight(UnshotLight u) { return u != UnshotLight::ignored; }

struct BakeOptions {
  InputGeometry input_geometry = InputGeometry::polygons;
  BasisKind basis = BasisKind::haar;
  VisibilityKind visibility = VisibilityKind::embree;
  // Cell edge of the voxel and hybrid components' grid (metres); 0 picks one from the scene.
  double voxel_size = 0.0;
  LinkPolicy links = LinkPolicy::top;
  SolverKind solver = SolverKind::shooting;
  OracleKind oracle = OracleKind::transfer_error;

  // Stop when the unshot fraction of the injected power is below it (gathering: when a sweep
  // changes the flux by less than this share of it); unset, the solver's own (residualOf).
  std::optional<double> residual;
  double time_limit_s = std::numeric_limits<double>::infinity();
  int threads = 0;         // 0: all cores
  // The whole process's resident memory the bake keeps near (MiB; 0: no budget). See
  // engine/plan/memory_plan.h: what the scene and its ray-tracing index hold is measured,
  // a lightmap page and the outputs are set aside, and the rest is the mesh's.
  double memory_budget_mib = 0.0;
  // The shooting solve's resident hierarchies (MiB of SolverMesh::meshBytes; 0: all in
  // memory). The others are paged out to the element store, so it needs checkpoints on (the
  // SQLite store). The outputs read them back through a cache of the same size.
  double mesh_cache_mib = 0.0;
  size_t meshCacheBytes() const { return static_cast<size_t>(mesh_cache_mib * 1048576.0); }
  // Under a memory budget, the mesh's share is the paged solve's cache where the hierarchies
  // have the SQLite store to go to (and no reader needs them all while the solve runs: the
  // point series, the gathering solver); else the mesh stops refining at it.
  bool pagedUnderBudget() const {
    return memory_budget_mib > 0.0 && checkpoint_interval_s > 0.0 && !points_series && solver == SolverKind::shooting;
  }
  // Paged, the next shooter is chosen among the surfaces with at least (1 − this) × the largest
  // unshot flux, the one whose shot reads the fewest hierarchies from the store (Teller et al.'s
  // ordered shooting); 0: always the largest.
  double locality_window = 0.1;

  // Oracle: refine an interaction when its estimated transfer error exceeds this fraction of
  // the total power injected into the scene.
  double oracle_tolerance = 2e-4;
  // Elements are not refined below this edge length (metres); 0 picks one from the scene.
  double min_element_size = 0.0;
  // The solve runs again on the mesh the previous pass refined, until a pass grows the mesh by
  // less than 1% (at most this many passes): otherwise a transfer deposited before a later shot
  // subdivided its receiver stays spread evenly over the pieces (the order effect of
  // progressive hierarchical radiosity).
  int passes = 4;
  int receiver_quadrature = 3;  // Gauss–Legendre points per axis on a receiver element (at least
                                // the basis order + 1 for M2/M3)
  // Non-standard decomposition: an element more than this many times longer than wide is cut
  // into four strips across its length instead of into quadrants; 0 or infinity: always
  // quadrants.
  double strip_aspect = 4.0;
  int link_rays = 2048;         // rays cast from a surface the first time it shoots
  // 0: a surface shoots to what its own link rays hit. Above 0: every surface's links are found
  // before the first shot and a surface also shoots to each one whose rays hit it that share
  // of the time (thin surfaces most other surfaces' rays miss; LinkSet::findMutual).
  double mutual_link_share = 0.0;
  // The gathering solver keeps every refined link (16 bytes each) and refuses a scene whose
  // links would pass this many.
  size_t max_links = 20'000'000;

  // false: elements are never split, the mesh stays as constructed or loaded (the spectral
  // channel solves run on the mesh the luminance solve refined).
  bool refine_mesh = true;
  // false: the direct pass only, no shooting. The plan (engine/plan/bake_plan.h) sets it when nothing
  // reflects and nothing emits, so there is no interreflection phase to run.
  bool interreflection = true;
  UnshotLight unshot_light = UnshotLight::geometric_tail;
  // An uploaded job's bake (--confine-inputs): what it writes names its inputs relative to the
  // output folder or by their file names, never by the machine's paths (its folder is served).
  bool confined_paths = false;

  // Spectra (engine/spectral): input spectra for materials and lights, and the representation
  // light is carried in (automatic: rgb without spectra, else chosen by projection error).
  std::vector<SpectrumAssignment> spectra;
  SpectralChoice spectral = SpectralChoice::automatic;
  int bands = 81;  // band count of the `bands` representation, over 380–780 nm

  // Photometric files for glTF light nodes (--light NODE=FILE, the spec's "lights").
  std::vector<LightFile> light_files;
  // The CIE standard overcast sky, given by the illuminance it gives an unobstructed
  // horizontal plane (lux); 0: no sky.
  double sky_horizontal_illuminance_lux = 0.0;
  // Calculation grids, their statistics and the daylight factor (engine/lighting).
  LightingOptions lighting;
  // Light groups: each group's answer solved on the all-on bake's mesh, with its own lightmaps,
  // store and grid statistics (engine/groups).
  LightGroupOptions light_groups;

  // Checkpoints: the solver's state is committed to DIR/checkpoint.sqlite at most this
  // many seconds apart (0: no checkpoints, the element store stays in memory), and `resume`
  // continues from the last one instead of starting from the emission.
  double checkpoint_interval_s = 30.0;
  bool resume = false;
  // Error against run time: with calculation points, the illuminance at them is also
  // recorded while the solve runs, at solve times growing geometrically, into
  // DIR/illuminance_series.csv (the time spent recording is not counted in its times). A
  // spectral bake records its final answer only (its channel groups solve after the luminance).
  bool points_series = false;

  double texel_size = 0.0;      // metres; 0 picks one giving about `target_texels` texels
  TexelMethod lightmap_texels = TexelMethod::gathered;
  double texel_density = 0.0;   // texels per metre, texel_size's inverse (one of the two, or neither)
  // Also write lightmaps/checker_NNN.png: each chart's texels as a checkerboard, to see density.
  bool lightmap_checker = false;
  // Also write lightmaps/direction_NNN.{exr,png}: each texel's dominant light direction and its
  // directionality, for normal-mapped surfaces (gathered texels only).
  bool directional_lightmaps = false;
  size_t target_texels = 1u << 19;
  int lightmap_page_size = 2048;
};

// Which surfaces a point gathers from. `seen`: those facing it that one of 64 × 64 stratified,
// cosine-weighted rays from the point reaches, those whose frame reaches into the box of the
// rays' hit points (the small surfaces between the rays: chair legs, a desk's edge), and every
// emitting one facing it; a room beyond the walls the rays stopped at is left out. `facing`:
// every surface facing it, each leaf then found hidden or not by its own shadow rays; the point
// visits every leaf of the scene, so it costs points × leaves.
enum class QueryScope { seen, facing };

// The options of a further solve on a mesh another solve refined (a spectral channel group, a
// light group): no refinement, one pass (a second would repeat the first), and no state of its
// own: resumed, a further solve took the stored answer for its own, and its checkpoints wrote
// over the first solve's. Killed among them, a bake resumes at the first.
inline BakeOptions frozenMeshOptions(BakeOptions o) {
  o.refine_mesh = false;
  o.passes = 1;
  o.resume = false;
  o.checkpoint_interval_s = 0.0;
  return o;
}

// The residual a bake stops at: the option, else 0.05 for shooting whose unshot remainder is
// estimated (unshot_light: ambient), and 0.01 for gathering, whose last sweep's change is its
// error's measure, or when the remainder is ignored. On the classroom, shooting at 0.05 reads
// the 400 work-plane points within 0.5% of Radiance on the mean (+0.47%; +0.13% at 0.01) in
// 416 shots against 3,643.
inline double residualOf(const BakeOptions& o) {
  if (o.residual) return *o.residual;
  const bool estimated = o.solver == SolverKind::shooting && estimatesUnshotLight(o.unshot_light);
  return estimated ? 0.05 : 0.01;
}

}  // namespace rad
