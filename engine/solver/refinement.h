#pragma once
// The oracle's refinement of one shot: the shooter's unshot radiosity is transferred to each
// receiver surface, receiver and shooter elements split where the estimated transfer error
// (projection, visibility, source variation) passes the tolerance, and each transfer's Galerkin
// projection is deposited in the receiver's gathered light.
#include "engine/solver/links.h"
#include "engine/solver/solve_stats.h"
#include "engine/solver/solver_mesh.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace rad {

struct ShooterNode;

class Refiner {
 public:
  explicit Refiner(SolverMesh& mesh) : mesh_(mesh) {}

  // Deposits the shooter's unshot radiosity on `receivers` (refined by the oracle, or from
  // `kept` when given) into their elements' `gathered`; keeps the refined interactions in
  // `keep` when given, scaled. Returns the scale that brings the shot's form-factor sum to at
  // most 1 (or closes an enclosed shooter's): the caller applies it to the gathered light.
  // Each receiver is refined to its surface's tolerance × `injected_flux`. The raw sum goes into
  // `stats` (max_raw_form_factor_sum, shot_sums, and for an `enclosed` shooter its deficit).
  double transfer(uint32_t shooter, const std::vector<uint32_t>& receivers, const SolverMesh::ReceiverBlocks& blocks,
                  bool enclosed, double injected_flux, const std::vector<ReceiverLinks>* kept,
                  std::vector<ReceiverLinks>* keep, SolveStats& stats);
  // Off: an enclosed shooter's deficit is recorded but not restored (the gathering solver's
  // kernels serve every later radiosity of the source, which one scale does not fit).
  void setClosure(bool restore) { restore_closure_ = restore; }
  size_t refinedInteractions() const { return refined_interactions_; }
  void setRefinedInteractions(size_t n) { refined_interactions_ = n; }  // a resumed solve's count

 private:
  struct Interactions;
  void refine(const ShooterNode& shooter, uint32_t receiver, int32_t element, const Pieces& pieces, double eps,
              int depth, Interactions& interactions, bool unoccluded);
  // Adds a transfer's Galerkin projection to an element's gathered irradiance: unshot × the
  // projected kernel, or the projection of `received` where the shooter varied.
  static void deposit(SurfaceHierarchy& h, int32_t element, int order, const Rgb& unshot,
                      const BasisValues& projected, const std::vector<Rgb>& received);

  SolverMesh& mesh_;
  uint32_t shooter_surface_ = 0;           // the surface shooting now; read-only during a shot
  std::vector<Rgb> shooter_subtree_flux_;  // its subtreeUnshotFlux (not Haar); read-only during a shot
  size_t refined_interactions_ = 0;
  bool restore_closure_ = true;
};

}  // namespace rad
