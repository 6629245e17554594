#pragma once
// The light a shooting solve leaves unshot when it stops at its residual. Left out, every
// answer reads low by about the residual times the interreflected share of the light. The
// ambient estimate (Cohen et al. 1988's ambient term, made local): per unit of power shot net
// (P0 − U: the unshot flux after the direct pass less what is still unshot), the
// interreflection so far brought each surface r the flux w_r; the U still unshot is taken to
// reach the same surfaces in the same proportions over its own bounces, so r gains the flux
// U / (P0 − U) · w_r, per channel, spread as the light r has: its irradiance is scaled by
// 1 + U / (P0 − U) · w_r / E_r. Exact in a closed room of one reflectance (a furnace); what no
// light reached gains nothing, a sealed room or the part of a floor that runs under a wall into
// a dark one (a uniform addition lit it).
#include "engine/solver/solve_stats.h"
#include "engine/solver/solver_mesh.h"

#include <vector>

namespace rad {

class UnshotLightEstimate {
 public:
  // Its per-surface arrays are allocated here, with the solver's starting mesh, so that a memory
  // budget's measured base counts them.
  explicit UnshotLightEstimate(SolverMesh& mesh)
      : mesh_(mesh), direct_flux_(mesh.solution.surfaces.size()), reached_(mesh.solution.surfaces.size()) {}

  // After a direct pass: every surface's irradiance flux and the scene's unshot flux (P0).
  void recordDirectPass();
  // At the end of the solve: adds the ambient term to every surface the interreflection reached
  // and records it in `stats` (with UnshotLight::ignored or not `add`, only what is left unshot).
  void apply(SolveStats& stats, bool add = true);

  // Into the store (committed with the checkpoint that follows) when recorded since last put,
  // and back; false when the store holds none.
  void put(storage::ElementStore& store);
  bool get(const storage::ElementStore& store);

 private:
  SolverMesh& mesh_;
  std::vector<Rgb> direct_flux_;  // per surface, lm
  std::vector<Rgb> reached_;      // per surface: what the interreflection brought it (apply's)
  Rgb direct_unshot_{0.0};        // P0, lm
  bool recorded_ = false;
  bool changed_ = false;
};

}  // namespace rad
