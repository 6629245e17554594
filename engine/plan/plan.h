#pragma once
// The planning stage of a bake: what it runs in (the spectral plan), what it runs and leaves out
// (the bake plan), and, once the solver's starting mesh is built, how a memory budget is shared.
// Bad input and refused option combinations fail here, before anything is solved.
#include "engine/core/phase_clock.h"
#include "engine/options.h"
#include "engine/plan/bake_plan.h"
#include "engine/plan/memory_plan.h"
#include "engine/plan/spectral_plan.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"

#include <optional>
#include <string>
#include <vector>

namespace rad {

class Solver;

struct Plan {
  spectral::SpectralPlan spectra;
  bool spectral_solve = false;  // channels beyond RGB, solved after the luminance solve
  size_t imported_lights = 0;   // before the bake plan culled any
  BakePlan bake;
  BakeOptions solve_options;    // the options with the bake plan carried out
  std::optional<spectral::SpectralScene> spectral_scene;  // when spectral_solve
  std::optional<MemoryPlan> memory;                       // under a memory budget (planMemoryOf)
};

// Plans spectra (setting the scene's colours to their RGB projections), checks the options
// together, and plans the bake, carrying it out on `scene` (culled luminaires dropped) inside the
// clock's "plan" phase. Throws InputError naming `scene_name`.
Plan makePlan(Scene& scene, const std::vector<Polygon>& polygons, const BakeOptions& options,
              const std::string& scene_name, PhaseClock& clock);

// Under a memory budget, shares it out with what is resident now (the scene, its ray-tracing
// index and `solver`'s starting mesh) and sets the solver's mesh limit or cache from the mesh's
// share. Without a budget: nothing. Throws InputError when the budget is too small.
std::optional<MemoryPlan> planMemoryOf(const Scene& scene, const std::string& scene_name, const BakeOptions& options,
                                       Solver& solver);

}  // namespace rad
