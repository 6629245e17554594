#pragma once
// The solver's part of a checkpoint: the hierarchies changed since the last one, and one state
// record (the pass, the counters, the statistics and the convergence series so far), committed
// together so that a killed bake resumes from the last commit.
#include "engine/solver/links.h"
#include "engine/solver/solve_stats.h"
#include "engine/solver/solver_mesh.h"
#include "storage/element_store.h"

#include <chrono>
#include <cstddef>
#include <optional>

namespace rad {

// Whether the store holds a solver state record (options.resume continues it).
bool hasSolverCheckpoint(const storage::ElementStore& store);

// The shooting loop's own counters, recorded beside the mesh's.
struct LoopState {
  int pass = 0;            // the pass being solved
  size_t mesh_before = 0;  // the mesh size it began with
  double injected = 0.0;   // emitted plus first reflection of direct light (lm)
  size_t refined_interactions = 0;

  // Whether the mesh has grown by more than 1% in this pass: then another pass follows, if any remain.
  bool grewThisPass(size_t elements) const { return elements > mesh_before + mesh_before / 100; }
};

class SolverCheckpoint {
 public:
  explicit SolverCheckpoint(SolverMesh& mesh) : mesh_(mesh) {}

  bool exists() const { return hasSolverCheckpoint(mesh_.store); }
  // Commits the surfaces changed since the last checkpoint and the solver's state. With
  // checkpoints off (a spectral channel group) only the hierarchies: the luminance solve's
  // state record stays.
  void save(const LoopState& loop, const SolveStats& stats, double elapsed_s, bool finished);
  struct Resumed {
    double elapsed_s = 0.0;
    bool finished = false;
  };
  // The state of the last checkpoint into `loop`, `stats` and the mesh, the link lists found
  // before it into `links`; nullopt when there is none. Throws std::runtime_error when the
  // record is damaged or of another scene.
  std::optional<Resumed> load(LoopState& loop, LinkSet& links, SolveStats& stats);
  // Writes every surface's hierarchy to the store and commits it.
  void storeHierarchies();
  // Puts the hierarchies changed since they were last put (the store commits at checkpoint()).
  void putDirtyHierarchies();
  void restartClock() { last_checkpoint_ = std::chrono::steady_clock::now(); }
  double secondsSinceLast() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint_).count();
  }

 private:
  SolverMesh& mesh_;
  std::chrono::steady_clock::time_point last_checkpoint_{};
};

}  // namespace rad
