#include "engine/solver/solver.h"

#include "engine/solver/gathering_solver.h"
#include "engine/solver/shooting_solver.h"
#include "engine/solver/solver_checkpoint.h"

namespace rad {

std::unique_ptr<Solver> Solver::create(const Scene& scene, const std::vector<Polygon>& polygons,
                                       const Visibility& visibility, storage::ElementStore& store,
                                       const BakeOptions& options) {
  switch (options.solver) {
    case SolverKind::shooting: return std::make_unique<ShootingSolver>(scene, polygons, visibility, store, options);
    case SolverKind::gathering: return std::make_unique<GatheringSolver>(scene, polygons, visibility, store, options);
  }
  throw InputError("unknown solver");
}

}  // namespace rad
