#pragma once
// Progressive (Southwell) shooting over M1/M2/M3 hierarchies: the direct pass, then shots from
// the surface with the most unshot flux, each refined by the oracle, until the unshot fraction
// reaches the residual or the time runs out; further passes restart from the emission on the
// mesh the last one refined. The link policy (--links) says what a surface keeps between its
// shots: nothing, the surfaces it sees (top), or every refined interaction (all, Haar only).
#include "engine/solver/direct_pass.h"
#include "engine/solver/geometric_tail.h"
#include "engine/solver/links.h"
#include "engine/solver/refinement.h"
#include "engine/solver/shooter_queue.h"
#include "engine/solver/solver.h"
#include "engine/solver/solver_checkpoint.h"
#include "engine/solver/unshot_light.h"

#include <chrono>
#include <optional>
#include <vector>

namespace rad {

class ShootingSolver final : public Solver {
 public:
  ShootingSolver(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& visibility,
                 storage::ElementStore& store, const BakeOptions& options);

  // Direct light of the punctual lights, then shooting until the residual or time limit.
  // Resumes the store's checkpoint when options.resume.
  SolveStats solve(const Progress& progress = {}) override;

  // With --links all on a frozen mesh: the solve starts from another solve's kept links (its
  // shooters deposit through them, casting no ray), and hands its own on when it has ended.
  void seedKeptLinks(KeptLinkTable table) { seed_ = std::move(table); }
  KeptLinkTable takeKeptLinks() { return kept_.release(); }

 private:
  // `resumed`: the pass continues from a checkpoint (its direct light is in the hierarchies).
  void solvePass(SolveStats& stats, std::chrono::steady_clock::time_point t0, const Progress& progress, bool resumed);
  // Refines each receiver to its surface's tolerance × `injected_flux`.
  void shoot(uint32_t shooter, double injected_flux, SolveStats& stats);
  // Commits the surfaces changed since the last checkpoint and the solver's counters, so a
  // killed bake resumes from here.
  void saveCheckpoint(const SolveStats& stats, double elapsed_s, bool finished);
  std::optional<SolverCheckpoint::Resumed> loadCheckpoint(SolveStats& stats);

  LinkSet links_;
  KeptLinks kept_;
  std::optional<KeptLinkTable> seed_;
  Refiner refiner_;
  DirectPass direct_;
  ShooterQueue queue_;
  SolverCheckpoint checkpoint_;
  LoopState loop_;
  UnshotLightEstimate unshot_light_;
  GeometricTail tail_;
};

}  // namespace rad
