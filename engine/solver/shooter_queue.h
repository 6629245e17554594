#pragma once
// Which surface shoots next: the one with the most unshot flux (Southwell), surfaces within
// rounding of each other in index order; with a paged store, among those with nearly the most,
// the one whose shot reads the fewest hierarchies back (options.locality_window).
#include "engine/solver/links.h"
#include "engine/solver/solver_mesh.h"

#include <cstdint>
#include <vector>

namespace rad {

class ShooterQueue {
 public:
  ShooterQueue(const SolverMesh& mesh, const LinkSet& links) : mesh_(mesh), links_(links) {}

  // The next shooter (-1 when none has unshot flux); also sums all of it.
  int32_t select(double& total_unshot_lm) const;
  double totalUnshot() const;

 private:
  // options.locality_window, when paged; `unshot` is every surface's flux.
  int32_t localShooter(const std::vector<double>& unshot, double best_lm) const;

  const SolverMesh& mesh_;
  const LinkSet& links_;
};

}  // namespace rad
