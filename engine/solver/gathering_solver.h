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
#include "engine/solver/shooting_solver.h"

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

class GatheringSolver {
 public:
  // Solves on `mesh`'s hierarchies with its direct pass and oracle (Haar only: throws
  // InputError when the bake or a surface asks for another basis).
  GatheringSolver(ShootingSolver& mesh, const std::vector<Polygon>& polygons, const BakeOptions& options);

  // The direct pass, then rounds of link refinement and Gauss–Seidel sweeps. Throws InputError
  // when the links would pass `max_links`. `progress` hears each sweep. The time limit is
  // looked at after each sweep: a round's link refinement is not cut short (half a link set
  // would be a wrong answer, not a rough one).
  SolveStats solve(const std::function<void(const ConvergencePoint&, size_t sweeps)>& progress = {});

 private:
  void keepDirectIrradiance();
  void inheritDirect(const std::vector<size_t>& sizes_before);
  size_t buildLinks(double injected_flux, SolveStats& stats);
  double gatherInto(uint32_t receiver);
  double sweep();

  ShootingSolver& mesh_;
  const std::vector<Polygon>& polygons_;
  BakeOptions options_;
  std::vector<std::vector<GatherLink>> links_;  // per receiver surface
  std::vector<std::vector<Rgb>> direct_;       // per surface, per element: E_direct (lux)
  std::vector<double> previous_;               // a receiver's leaf radiosities before its gather
};

}  // namespace rad
