#pragma once
// The plan of a bake: before solving, from the scene and the options, what the scene needs and
// what it does not, each omission with its reason. report.json's `plan` is its record: `chosen`
// (every component with its parameters) and `left_out` (what, reason).
#include "engine/options.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/spectral/channel_solve.h"
#include "engine/plan/spectral_plan.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace rad {

struct Omission {
  std::string what;
  std::string reason;
};

struct BakePlan {
  // false: no material reflects and none emits, so after the direct pass there is nothing to
  // shoot (the direct pass still runs).
  bool interreflection = true;
  bool voxel_grid = false;                 // needsVoxelGrid(options)
  std::vector<std::string> culled_lights;  // luminaires that reach no surface, by name
  std::vector<uint32_t> unbaked_polygons;  // in regions with bake: false: no lightmap
  std::vector<Omission> left_out;
};

// Whether a component of the bake reads the OpenVDB voxel grid (visibility voxel or hybrid):
// the grid is built only then.
bool needsVoxelGrid(const BakeOptions& options);

// Whether `light` can reach any side of any polygon that receives light (the front, and the
// back of double-sided materials).
bool lightReachesAnySurface(const PunctualLight& light, const Scene& scene, const std::vector<Polygon>& polygons);

// Decides what the bake runs and what it leaves out. `spectra` is the spectral representation
// already chosen (its reason explains the many-band omission).
BakePlan planBake(const Scene& scene, const std::vector<Polygon>& polygons, const BakeOptions& options,
                  const spectral::SpectralPlan& spectra);

// Carries the plan out on the scene and the options of the solve: drops the culled
// luminaires and switches off the interreflection phase when the plan left it out.
void applyPlan(const BakePlan& plan, Scene& scene, BakeOptions& options);

// report.json's `plan`: {"chosen": {...}, "left_out": [{"what", "reason"}, ...]}. `channels` is
// the spectral channel solves' record when they ran.
nlohmann::json planReport(const BakePlan& plan, const Scene& scene, const BakeOptions& options,
                          const spectral::SpectralPlan& spectra, const spectral::ChannelSolveStats* channels);

}  // namespace rad
