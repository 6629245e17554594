#include "engine/plan/option_checks.h"

#include "engine/core/types.h"

namespace rad {

void checkOptionCombinations(const BakeOptions& options, bool spectral_solve, bool has_sky,
                             const std::string& scene_name) {
  // The channel groups take their emission from the spectra; the sky has none yet, and carrying
  // its RGB into every group would be wrong light, so the combination is refused.
  if (spectral_solve && options.solver == SolverKind::gathering)
    throw InputError(scene_name + ": the gathering solver carries RGB only: bake it with "
                     "--spectral rgb, or with --solver shooting");
  if (spectral_solve && has_sky)
    throw InputError(scene_name + ": the overcast sky has no spectrum yet: bake it with --spectral rgb, or without the sky");
  if (options.mesh_cache_mib > 0.0 && options.checkpoint_interval_s <= 0.0)
    throw InputError(scene_name + ": mesh_cache_mib pages hierarchies out to the SQLite element "
                     "store, which checkpoints off leave in memory: set checkpoint_interval_s above 0");
  if (options.mesh_cache_mib > 0.0 && options.points_series)
    throw InputError(scene_name + ": points_series reads every hierarchy while the solve runs, "
                     "which mesh_cache_mib keeps out of memory: use one or the other");
  // The directions come from the gathered texels' light, which the element texels do not compute.
  if (options.directional_lightmaps && options.lightmap_texels != TexelMethod::gathered)
    throw InputError(scene_name + ": directional_lightmaps takes the light's directions from the gathered texels: "
                     "bake it with --lightmap-texels gathered, or without directional_lightmaps");
}

}  // namespace rad
