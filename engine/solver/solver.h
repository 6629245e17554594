#pragma once
// A solver of the radiosity equation on the scene's element hierarchies, built by name from the
// job spec's `solver` component (options.solver): "shooting" (progressive, Southwell; the
// default) or "gathering" (Gauss–Seidel over kept links; Haar and RGB only). Each owns the
// SolverMesh it refines; the bake and the outputs read the solution from it.
#include "engine/options.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/solver/solve_stats.h"
#include "engine/solver/solver_checkpoint.h"
#include "engine/solver/solver_mesh.h"
#include "engine/visibility/visibility.h"
#include "storage/element_store.h"

#include <functional>
#include <memory>
#include <string_view>
#include <vector>

namespace rad {

class Solver {
 public:
  // Hears each shot (shooting) or sweep (gathering): the series point and the count so far.
  using Progress = std::function<void(const ConvergencePoint&, size_t steps)>;

  // The solver options.solver names. Throws InputError when the scene or the options do not
  // fit it (the gathering solver's Haar-only basis, --links all with another basis).
  static std::unique_ptr<Solver> create(const Scene& scene, const std::vector<Polygon>& polygons,
                                        const Visibility& visibility, storage::ElementStore& store,
                                        const BakeOptions& options);
  virtual ~Solver() = default;
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  // Direct light, then the interreflection until the residual or the time limit.
  virtual SolveStats solve(const Progress& progress = {}) = 0;

  SolverMesh& mesh() { return mesh_; }
  const SolverMesh& mesh() const { return mesh_; }
  const Solution& solution() const { return mesh_.solution; }
  Solution& solution() { return mesh_.solution; }

  // Reads every surface's hierarchy back from the store (a finished or checkpointed bake).
  void loadHierarchies() { mesh_.loadHierarchies(); }
  // Whether the store holds a checkpoint of this solver's state (options.resume continues it).
  bool hasCheckpoint() const { return hasSolverCheckpoint(mesh_.store); }
  void setSurfaceBasis(uint32_t surface, BasisKind basis) { mesh_.setSurfaceBasis(surface, basis); }
  double minElementSize() const { return mesh_.min_size; }
  // A memory budget's share for the mesh: once meshBytes reaches `bytes`, no element is split again.
  void setMeshByteLimit(size_t bytes) { mesh_.mesh_byte_limit = bytes; }
  // ... or, with the SQLite store, the share the paged solve keeps in memory (mesh_cache_mib's
  // limit): the mesh refines on, what does not fit lives in the store.
  void setMeshCacheBytes(size_t bytes) { mesh_.pager.setLimit(bytes); }
  bool paged() const { return mesh_.pager.enabled(); }
  size_t meshCacheBytes() const { return mesh_.pager.limit(); }
  size_t meshBytes() const { return mesh_.meshBytes(); }
  size_t meshElements() const { return mesh_.meshElements(); }
  // The bounded working set of the paged solve (options.mesh_cache_mib).
  const PagerCounters& pagerCounters() const { return mesh_.pager.counters(); }
  // The outputs' reads of the paged-out hierarchies, once a paged solve has ended.
  OutputCacheCounters outputCacheCounters() const {
    return mesh_.output_cache ? mesh_.output_cache->counters() : OutputCacheCounters{};
  }

 protected:
  Solver(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& visibility,
         storage::ElementStore& store, const BakeOptions& options)
      : mesh_(scene, polygons, visibility, store, options) {}

  SolverMesh mesh_;
};

}  // namespace rad
