#pragma once
// What every part of a solve works on: the scene's surfaces with their element hierarchies
// (the solution), the paged working set, the memory budget's limit on refinement, and which
// surfaces changed since they were stored or counted. The direct pass, the links, the oracle,
// the shooter queue and the checkpoint each hold a reference to one SolverMesh.
#include "engine/options.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/mesh/hierarchy.h"
#include "engine/mesh/hierarchy_pager.h"
#include "engine/mesh/solution.h"
#include "engine/solver/solve_stats.h"
#include "engine/solver/surface_tallies.h"
#include "engine/visibility/visibility.h"
#include "storage/element_store.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstddef>
#include <cstring>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

namespace rad {

class SolverMesh {
 public:
  // One surface per lit side of each polygon, each at its emission, in its region's basis.
  // Throws InputError when --links all meets a basis other than Haar.
  SolverMesh(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& visibility,
             storage::ElementStore& store, const BakeOptions& options);
  SolverMesh(const SolverMesh&) = delete;
  SolverMesh& operator=(const SolverMesh&) = delete;

  // Solves one surface in another basis than the bake's (before solve; a glTF region's choice).
  void setSurfaceBasis(uint32_t surface, BasisKind basis);
  // Reads every surface's hierarchy back from the store (a finished or checkpointed bake).
  // Throws std::runtime_error when a record is missing or does not fit.
  void loadHierarchies();
  // Every element of every hierarchy to its emission, one surface at a time.
  void resetToEmission();

  void markDirty(uint32_t surface) {
    dirty[surface] = 1;
    tallies.markChanged(surface);
  }
  // Every element of every surface, resident or paged out.
  size_t meshElements() const;
  // Every surface's irradiance flux (lm; into `irradiance_flux`, sized to the surfaces) and the
  // scene's unshot flux: one pass over the hierarchies.
  void measureFluxes(std::vector<Rgb>& irradiance_flux, Rgb& unshot);
  // Each element's record and side arrays, twice over for the vectors' spare capacity, and the
  // kept links' bytes.
  size_t meshBytes() const;
  bool meshGrows() const { return options.refine_mesh && !mesh_frozen; }
  // Stops refinement once meshBytes reaches the budget's share (mesh_byte_limit).
  void freezeMeshOverLimit();
  void recordMeshBudget(SolveStats& stats) const;
  // Paged: every hierarchy put out to the store, and the solution reads them back through
  // a cache of the mesh cache's size (unpaged: nothing to do).
  void pageOutForOutputs();

  // [begin, end) of a shot's receivers: paged, blocks that fit the mesh cache beside the
  // shooter, else one.
  using ReceiverBlocks = std::vector<std::pair<size_t, size_t>>;
  ReceiverBlocks receiverBlocks(const std::vector<uint32_t>& receivers) const;
  // op(i) for every receiver index, in parallel within a block; a block's hierarchies are pinned
  // while it runs and, when there are several blocks, released after (the shooter stays pinned):
  // a shot that sees more than the cache holds puts its receivers out as it goes. Each receiver's
  // work is its own, so the blocks do not change the answer.
  template <class Op>
  void forReceiverBlocks(uint32_t shooter, const std::vector<uint32_t>& receivers, const ReceiverBlocks& blocks,
                         Op&& op);

  // Every surface's unshot flux (lm), from the tallies while a shooting loop keeps them.
  const std::vector<double>& unshotOfEverySurface() const;

  const Scene& scene;
  const std::vector<Polygon>& polygons;
  const Visibility& vis;
  storage::ElementStore& store;
  const BakeOptions options;
  Solution solution;
  std::vector<Pieces> root_pieces;  // per polygon
  double min_size = 0.0;
  // A memory budget's share for the mesh: once meshBytes reaches it, no element is split again.
  // Checked between shots and between blocks of surfaces in the direct pass, so where the mesh
  // stops does not depend on the thread count.
  size_t mesh_byte_limit = std::numeric_limits<size_t>::max();
  bool mesh_frozen = false;
  size_t mesh_frozen_at_elements = 0;
  double direct_coarsening = 1.0;  // the direct pass's element size over the unbounded one's
  size_t kept_link_bytes = 0;      // --links all: the refined interactions held (KeptLinks)
  std::vector<char> dirty;         // per surface: changed since it was last put in the store
  // After solution and dirty, which it holds by reference.
  HierarchyPager pager;
  std::shared_ptr<StoredHierarchyCache> output_cache;
  SurfaceTallies tallies{pager};

 private:
  mutable std::vector<double> unshot_scratch_;  // unshotOfEverySurface's, when no tallies are kept
};

template <class Op>
void SolverMesh::forReceiverBlocks(uint32_t shooter, const std::vector<uint32_t>& receivers,
                                   const ReceiverBlocks& blocks, Op&& op) {
  const bool one_block = blocks.size() == 1;
  for (const auto& [begin, end] : blocks) {
    for (size_t li = begin; li < end; ++li) pager.pin(receivers[li]);
    tbb::parallel_for(tbb::blocked_range<size_t>(begin, end, 1), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t li = range.begin(); li != range.end(); ++li) op(li);
    });
    // One block stays pinned for the next sweep; more go out to the store as they are done.
    if (!one_block) pager.releaseAllBut(shooter);
  }
}

// The bytes of a plain array, for a store record.
inline std::vector<std::byte> toBytes(const void* data, size_t size) {
  std::vector<std::byte> bytes(size);
  if (size) std::memcpy(bytes.data(), data, size);
  return bytes;
}

}  // namespace rad
