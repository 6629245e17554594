#include "engine/solver/shooter_queue.h"

namespace rad {
namespace {

// Unshot powers closer than this relative difference count as equal when choosing the shooter.
constexpr double kShooterTie = 1e-9;

}  // namespace

int32_t ShooterQueue::select(double& total_unshot_lm) const {
  const std::vector<double>& unshot = mesh_.unshotOfEverySurface();
  int32_t best = -1;
  double best_lm = 0.0;
  total_unshot_lm = 0.0;
  for (uint32_t s = 0; s < unshot.size(); ++s) {
    const double u = unshot[s];
    total_unshot_lm += u;
    // Surfaces within rounding of each other (a symmetric room's equal walls) go in index
    // order: a plain > would let the last bits, which move with the emission's scale, pick
    // another shooter and so another mesh.
    if (u > best_lm * (1.0 + kShooterTie)) {
      best_lm = u;
      best = static_cast<int32_t>(s);
    }
  }
  const bool local = mesh_.pager.enabled() && mesh_.options.locality_window > 0.0;
  return local && best >= 0 ? localShooter(unshot, best_lm) : best;
}

// Teller et al.'s ordering, for a store larger than the cache: among the surfaces with nearly
// the most unshot flux, the one whose shot reads the fewest hierarchies back from the store
// (itself and its receivers, where its links are known); ties to the larger flux, then the
// lower index, so the order does not depend on the thread count.
int32_t ShooterQueue::localShooter(const std::vector<double>& unshot, double best_lm) const {
  const double floor_lm = best_lm * (1.0 - mesh_.options.locality_window);
  int32_t chosen = -1;
  size_t chosen_misses = 0;
  double chosen_lm = 0.0;
  for (uint32_t s = 0; s < unshot.size(); ++s) {
    const double u = unshot[s];
    if (!(u > 0.0) || u < floor_lm) continue;
    size_t misses = mesh_.pager.resident(s) ? 0 : 1;
    if (links_.known(s))
      for (const uint32_t r : links_.knownLinks(s)) misses += mesh_.pager.resident(r) ? 0 : 1;
    if (chosen < 0 || misses < chosen_misses || (misses == chosen_misses && u > chosen_lm * (1.0 + kShooterTie))) {
      chosen = static_cast<int32_t>(s);
      chosen_misses = misses;
      chosen_lm = u;
    }
  }
  return chosen;
}

double ShooterQueue::totalUnshot() const {
  double total = 0.0;
  select(total);
  return total;
}

}  // namespace rad
