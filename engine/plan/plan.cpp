#include "engine/plan/plan.h"

#include "engine/core/memory.h"
#include "engine/plan/option_checks.h"
#include "engine/solver/solver.h"

#include <algorithm>
#include <filesystem>
#include <system_error>

namespace rad {

Plan makePlan(Scene& scene, const std::vector<Polygon>& polygons, const BakeOptions& options,
              const std::string& scene_name, PhaseClock& clock) {
  Plan plan;
  // Spectra are read and checked before anything is solved, so bad input fails early.
  plan.spectra = spectral::planSpectra(scene, options);
  spectral::applyRgbProjections(scene, plan.spectra);
  plan.spectral_solve = plan.spectra.basis.representation() != spectral::Representation::rgb;
  checkOptionCombinations(options, plan.spectral_solve, scene.sky.has_value(), scene_name);
  // The plan culls luminaires, so it comes before anything indexes the scene's lights.
  plan.imported_lights = scene.lights.size();
  clock.start("plan");
  plan.bake = planBake(scene, polygons, options, plan.spectra);
  plan.solve_options = options;
  applyPlan(plan.bake, scene, plan.solve_options);
  clock.stop();
  if (plan.spectral_solve) plan.spectral_scene = spectral::spectralScene(scene, plan.spectra);
  return plan;
}

std::optional<MemoryPlan> planMemoryOf(const Scene& scene, const std::string& scene_name, const BakeOptions& options,
                                       Solver& solver) {
  if (budgetBytes(options) == 0) return std::nullopt;
  std::error_code no_size;
  const auto source_bytes = scene.source.empty() ? 0 : std::filesystem::file_size(scene.source, no_size);
  const MemoryPlan memory = planMemory(scene_name, options, currentRssBytes(), solver.meshBytes(),
                                       glbWriterBytes(scene.triangles.size(), no_size ? 0 : size_t(source_bytes)));
  if (options.pagedUnderBudget()) {
    const size_t asked = options.meshCacheBytes();
    solver.setMeshCacheBytes(asked > 0 ? std::min(asked, memory.mesh) : memory.mesh);
  } else {
    solver.setMeshByteLimit(memory.mesh);
  }
  return memory;
}

}  // namespace rad
