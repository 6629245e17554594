#pragma once
// A spectral bake with K channels, on the solver that carries three.
//
// The luminance solve (the scene in RGB) has refined the mesh and found the links. The channels
// are then solved three at a time on that mesh, frozen, each group a full shooting solve whose
// "red, green, blue" are three of the K channels; the links come from the store, so no group
// casts link rays again. Every channel is linear in its own emission and reflectance, so the
// groups are independent, and each element's Rec.709 value is Σ_k c_k · rec709(channel k).
// Cost: ceil(K/3) more solves (a group whose channels no source emits in is skipped); memory:
// one extra copy of the element values, whatever K.
#include "engine/options.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/solver/shooting_solver.h"
#include "engine/plan/spectral_plan.h"
#include "storage/element_store.h"

#include <functional>
#include <vector>

namespace rad::spectral {

struct ChannelSolveStats {
  size_t group_solves = 0;    // solves run (one per group of three channels with light)
  size_t groups_skipped = 0;  // groups no source emits in
  SolveStats total;           // summed over the groups; convergence series concatenated
};

// Replaces `solution`'s element values (the luminance solve's, whose mesh every group reuses)
// with the Rec.709 sum over the channels of `spectral`, and stores them in `store`.
ChannelSolveStats solveChannels(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& vis,
                                storage::ElementStore& store, const BakeOptions& options,
                                const SpectralScene& spectral, Solution& solution, double elapsed_s,
                                const std::function<void(const ConvergencePoint&, size_t shots)>& progress = {});

}  // namespace rad::spectral
