#pragma once
// Hierarchical (wavelet) gathering, the classical solver the seed began with (§5.8; Hanrahan,
// Salzman and Aupperle 1991): the links between the surfaces are refined once by the shooting
// solver's oracle, weighted by the radiosity their source has, and kept with their kernel values;
// then Gauss–Seidel sweeps gather B = π·L_e + ρ·(E_direct + Σ K·B) over them with push-pull until
// a sweep changes the scene's flux by less than the residual. A second round refines the links
// again with the solved radiosity (light that arrived only by reflection weighs in the oracle
// too), until a round grows the mesh by less than 1%. Memory grows with the links: this is the
// reference for small scenes, and it refuses a scene whose links pass `max_links`.
#include "engine/options.h"
#include "engine/scene/polygon.h"
#include "engine/solver/direct_pass.h"
#include "engine/solver/links.h"
#include "engine/solver/refinement.h"
#include "engine/solver/solver.h"
#include "engine/solver/solver_checkpoint.h"

#include <functional>
#include <vector>

namespace rad {

// A kept link as the sweep reads it (grouped by receiver surface): the receiver element gathers
// `kernel` × the source element's radiosity.
struct GatherLink {
  int32_t receiver_element = 0;
  uint32_t source_surface = 0;
  int32_t source_element = 0;
  float kernel = 0.0f;
};

class GatheringSolver final : public Solver {
 public:
  // Haar only: throws InputError when the bake or a surface asks for another basis.
  GatheringSolver(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& visibility,
                  storage::ElementStore& store, const BakeOptions& options);

  // The direct pass, then rounds of link refinement and Gauss–Seidel sweeps. Throws InputError
  // when the links would pass `max_links`. `progress` hears each sweep. The time limit is
  // looked at after each sweep: a round's link refinement is not cut short (half a link set
  // would be a wrong answer, not a rough one).
  SolveStats solve(const Progress& progress = {}) override;

 private:
  // Every element to its emission, then the direct pass; returns its (surface, light) pairs.
  size_t startFromEmission();
  // The refined interactions of `source` with the surfaces it sees, as the oracle picks them
  // for the radiosity it has now (each receiver refined to its tolerance × `injected_flux`),
  // their kernels scaled so that its form-factor sum is at most 1. May split receiver elements;
  // leaves every element value as it was.
  std::vector<ReceiverLinks> linksFrom(uint32_t source, double injected_flux, SolveStats& stats);
  void keepDirectIrradiance();
  void inheritDirect(const std::vector<size_t>& sizes_before);
  size_t buildLinks(double injected_flux, SolveStats& stats);
  double gatherInto(uint32_t receiver);
  double sweep();

  LinkSet links_;
  Refiner refiner_;
  DirectPass direct_pass_;
  SolverCheckpoint checkpoint_;
  std::vector<std::vector<GatherLink>> gather_links_;  // per receiver surface
  std::vector<std::vector<Rgb>> direct_;       // per surface, per element: E_direct (lux)
  std::vector<double> previous_;               // a receiver's leaf radiosities before its gather
};

}  // namespace rad
