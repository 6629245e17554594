#pragma once
// Progressive (Southwell) shooting over M1/M2/M3 hierarchies. The link policy (--links) says
// what a surface keeps between its shots: nothing, the surfaces it sees (top), or every refined
// interaction (all, Haar only).
#include "engine/options.h"
#include "engine/scene/polygon.h"
#include "engine/scene/scene.h"
#include "engine/solver/hierarchy.h"
#include "engine/solver/hierarchy_pager.h"
#include "engine/solver/solution.h"
#include "engine/visibility/visibility.h"
#include "storage/element_store.h"

#include <chrono>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <vector>

namespace rad {

struct ConvergencePoint {
  double t_s = 0.0;
  double residual = 1.0;         // the unshot fraction: the stopping criterion
  double unshot_fraction = 1.0;
  size_t elements = 0;
  size_t rss_bytes = 0;
  int pass = 1;  // each pass restarts from the emission on the mesh the last one refined
};

struct SolveStats {
  size_t shots = 0;
  int passes = 0;  // solves run; the last ran on the mesh the one before it left unchanged
  size_t top_level_links = 0;       // stored (0 with --links none)
  size_t refined_interactions = 0;  // computed (and discarded unless kept)
  // --links all and gathering: the refined interactions kept (the largest set held at once:
  // each pass or round starts them again) and their bytes; shots that reused kept ones.
  size_t stored_links = 0;
  size_t stored_link_bytes = 0;
  size_t reused_shots = 0;
  int iterations = 0;  // gathering: Gauss–Seidel sweeps, over every round
  double injected_flux_lm = 0.0;    // emitted plus first reflection of direct light
  double direct_s = 0.0;
  size_t direct_light_pairs = 0;  // (surface, punctual light) pairs evaluated after culling
  double shooting_s = 0.0;
  bool converged = false;
  bool stopped_by_time = false;
  // Under a memory budget (setMeshByteLimit): the mesh stopped growing, at this many elements.
  bool mesh_frozen_by_budget = false;
  size_t mesh_frozen_at_elements = 0;
  // The direct pass's element size over the unbounded one's (1; 2, 4, ... when it started
  // again coarser to fit the budget).
  double direct_coarsening = 1.0;
  // Energy accounting: the largest flux received in one shot over the flux shot (the
  // shooter's form-factor sum; quadrature next to the shooter and coincident receivers can
  // push it over 1, and the shot is then scaled back to 1), and the largest rise of the total unshot
  // power in one shot (a shot can only lower it when every reflectance is below 1).
  double max_form_factor_sum = 0.0;      // as delivered, after the conservation clamp
  double max_raw_form_factor_sum = 0.0;  // as the quadrature gave it
  uint32_t max_form_factor_surface = 0;  // the shooter of the raw maximum
  double max_power_created_lm = 0.0;
  // An enclosed shooter (every link-discovery ray hit a receiving surface) sends all its light
  // somewhere, so its form-factor sum is 1; a quadrature deficit below kClosureDeficit is
  // restored to 1 (without it a closed room of reflectance 0.999 lost a quarter of its light
  // over its thousand bounces). The largest deficit restored, and how many shots were.
  double max_closure_deficit = 0.0;
  size_t closed_shots = 0;
  std::vector<ConvergencePoint> convergence;
};

// Adds the statistics of a further solve on the same mesh (a spectral channel group) to `total`:
// counts and times summed, bounds maximised, its convergence series appended with its times
// shifted by `t_offset` and its passes by `pass_offset`.
void accumulateStats(SolveStats& total, const SolveStats& part, double t_offset, int pass_offset);

struct ShooterNode;
struct DirectSource;

// A refined interaction kept for reuse: the receiver element gathers `kernel` times the source
// element's radiosity (the kernel is the receiver-averaged form factor to the source element
// with its visibility: irradiance per unit radiosity).
struct StoredLink {
  int32_t receiver_element = 0;
  int32_t source_element = 0;
  double kernel = 0.0;
};
// The links of one source to one receiver surface.
struct ReceiverLinks {
  uint32_t receiver = 0;
  std::vector<StoredLink> links;
};
size_t linkBytes(const std::vector<ReceiverLinks>& links);

class ShootingSolver {
 public:
  ShootingSolver(const Scene& scene, const std::vector<Polygon>& polygons,
                 const Visibility& visibility, storage::ElementStore& store,
                 const BakeOptions& options);

  // Direct light of the punctual lights, then shooting until the residual or time limit.
  SolveStats solve(const std::function<void(const ConvergencePoint&, size_t shots)>& progress = {});

  // Reads every surface's hierarchy back from the store (a finished or checkpointed bake).
  // Throws std::runtime_error when a record is missing or does not fit.
  void loadHierarchies();
  // Whether the store holds a checkpoint of this solver's state (options.resume continues it).
  bool hasCheckpoint() const;
  // Solves one surface in another basis than the bake's (before solve; a glTF region's choice).
  void setSurfaceBasis(uint32_t surface, BasisKind basis);

  const Solution& solution() const { return solution_; }
  Solution& solution() { return solution_; }
  double minElementSize() const { return min_size_; }
  // A memory budget's share for the mesh: once the modelled bytes of the hierarchies and kept
  // links (meshBytes) reach `bytes`, no element is split again. Checked between shots and
  // between blocks of surfaces in the direct pass, so where the mesh stops does not depend on
  // the thread count.
  void setMeshByteLimit(size_t bytes) { mesh_byte_limit_ = bytes; }
  // ... or, with the SQLite store, the share the paged solve keeps in memory (mesh_cache_mib's
  // limit): the mesh refines on, what does not fit lives in the store.
  void setMeshCacheBytes(size_t bytes) { pager_.setLimit(bytes); }
  bool paged() const { return pager_.enabled(); }
  size_t meshCacheBytes() const { return pager_.limit(); }
  // Each element's record and side arrays, twice over for the vectors' spare capacity.
  size_t meshBytes() const;

  // Hooks the gathering solver builds on (the mesh, the direct pass and the oracle are one).
  // Resets every element to its emission and runs the direct pass; returns its (surface, light)
  // pairs.
  size_t startFromEmission();
  // The refined interactions of `source` with the surfaces it sees, as the oracle picks them
  // for the radiosity it has now (weighted by it, each receiver refined to its tolerance ×
  // `injected_flux`), their kernels
  // scaled so that its form-factor sum is at most 1. May split receiver elements; leaves every
  // element value as it was. Records the form-factor sums in `stats`.
  std::vector<ReceiverLinks> linksFrom(uint32_t source, double injected_flux, SolveStats& stats);
  // Writes every surface's hierarchy to the store and checkpoints it.
  void storeHierarchies();
  size_t topLevelLinks() const { return total_links_; }
  size_t refinedInteractions() const { return refined_interactions_; }
  // The bounded working set of the shooting solve (options.mesh_cache_mib).
  const PagerCounters& pagerCounters() const { return pager_.counters(); }
  // The outputs' reads of the paged-out hierarchies, once a paged solve has ended.
  OutputCacheCounters outputCacheCounters() const { return output_cache_ ? output_cache_->counters() : OutputCacheCounters{}; }
  // Every element of every surface, resident or paged out.
  size_t meshElements() const;

 private:
  void resetToEmission();
  bool meshGrows() const { return options_.refine_mesh && !mesh_frozen_; }
  void freezeMeshOverLimit();
  void recordMeshBudget(SolveStats& stats) const;
  // Paged: every hierarchy put out to the store, and the solution reads them back through
  // a cache of the mesh cache's size (unpaged: nothing to do).
  void pageOutForOutputs();
  // `resumed`: the pass continues from a checkpoint (its direct light is in the hierarchies).
  void solvePass(SolveStats& stats, std::chrono::steady_clock::time_point t0,
                 const std::function<void(const ConvergencePoint&, size_t shots)>& progress, bool resumed);
  // Commits the surfaces changed since the last checkpoint and the solver's counters, so a
  // killed bake resumes from here.
  void saveCheckpoint(const SolveStats& stats, double elapsed_s, bool finished);
  // The state of the last checkpoint into `stats` and the counters; false when there is none.
  struct Resumed {
    double elapsed_s = 0.0;
    bool finished = false;
  };
  std::optional<Resumed> loadCheckpoint(SolveStats& stats);
  void markDirty(uint32_t surface) {
    dirty_[surface] = 1;
    changed_[surface] = 1;
  }
  // Puts the hierarchies changed since they were last put (the store commits at checkpoint()).
  void putDirtyHierarchies();
  size_t directPass();  // returns the (surface, light) pairs the culling let through
  void directRefine(uint32_t surface, int32_t element, const Pieces& pieces, const DirectSource& source,
                    double eps, int depth);
  // Adds a transfer's Galerkin projection to an element's gathered irradiance: unshot × the
  // projected kernel, or the projection of `received` where the shooter varied.
  static void deposit(SurfaceHierarchy& h, int32_t element, int order, const Rgb& unshot,
                      const BasisValues& projected, const std::vector<Rgb>& received);
  bool lightCanReach(const PunctualLight& light, uint32_t surface) const;
  // The surfaces a punctual light's own rays (kLightRays of them, over the sphere) first hit,
  // ascending: what the direct pass needs to look at beyond the small and the near.
  std::vector<uint32_t> surfacesLightRaysHit(const PunctualLight& light) const;
  const std::vector<uint32_t>& linksOf(uint32_t surface);
  // Every surface's link list, found at once and made mutual (see the .cpp), into the store;
  // nothing when the store has them all already (a resumed bake).
  void findMutualLinks();
  struct DiscoveredLinks {
    std::vector<uint32_t> receivers;  // ascending
    std::vector<uint32_t> hits;       // how many of the rays hit each receiver
    uint32_t rays = 0;
    bool enclosed = false;  // every ray hit a receiving side: no light leaves the scene
  };
  DiscoveredLinks discoverLinks(uint32_t surface) const;
  // Refines each receiver to its surface's tolerance × `injected_flux`.
  void shoot(uint32_t shooter, double injected_flux, SolveStats& stats);
  struct Interactions;
  // [begin, end) of a shot's receivers: paged, blocks that fit the mesh cache beside the
  // shooter (ShootingSolver::transfer), else one.
  using ReceiverBlocks = std::vector<std::pair<size_t, size_t>>;
  ReceiverBlocks receiverBlocks(const std::vector<uint32_t>& receivers) const;
  // op(i) for every receiver index, in parallel within a block; a block's hierarchies are pinned
  // while it runs and, when there are several blocks, released after (the shooter stays pinned):
  // a shot that sees more than the cache holds puts its receivers out as it goes. Each receiver's
  // work is its own, so the blocks do not change the answer.
  template <class Op>
  void forReceiverBlocks(uint32_t shooter, const std::vector<uint32_t>& receivers, const ReceiverBlocks& blocks,
                         Op&& op);
  // Deposits the shooter's unshot radiosity on `receivers` (refined by the oracle, or from
  // `kept` when given) into their elements' `gathered`; keeps the refined interactions in
  // `keep` when given, scaled. Returns the scale that brings the shot's form-factor sum to at
  // most 1 (or closes an enclosed shooter's): the caller applies it to the gathered light.
  double transfer(uint32_t shooter, const std::vector<uint32_t>& receivers, const ReceiverBlocks& blocks,
                  bool enclosed, double injected_flux, const std::vector<ReceiverLinks>* kept,
                  std::vector<ReceiverLinks>* keep, SolveStats& stats);
  void refine(const ShooterNode& shooter, uint32_t receiver, int32_t element, const Pieces& pieces,
              double eps, int depth, Interactions& interactions, bool unoccluded);
  // The surface with the most unshot flux (-1 when none has any); also sums all of it.
  int32_t selectShooter(double& total_unshot_lm) const;
  // options.locality_window, when paged; `unshot` is every surface's flux.
  int32_t localShooter(const std::vector<double>& unshot, double best_lm) const;
  double totalUnshot() const;
  // Every surface's unshot flux (lm), from the tallies while a shooting loop keeps them.
  const std::vector<double>& unshotOfEverySurface() const;

  // Between the shots of a pass, every surface's unshot flux and element count, brought up to
  // date from the surfaces marked changed since (markDirty), so choosing a shooter reads one
  // array rather than every hierarchy's root, scattered in memory (1M building, 458,812
  // surfaces: 65% of the solve's samples were in that scan and in counting the elements).
  struct Tallies {
    bool live = false;
    std::vector<double> unshot_lm;
    std::vector<size_t> elements;
    size_t element_total = 0;
  };
  void startTallies();
  // The tallies with every changed surface counted again (a cache: mutable members).
  const Tallies& currentTallies() const;
  // Checks every tally against the hierarchies (a change not marked would have let the loop
  // choose from stale fluxes) when `check`, and stops keeping them.
  void stopTallies(bool check);

  const Scene& scene_;
  const std::vector<Polygon>& polygons_;
  const Visibility& vis_;
  storage::ElementStore& store_;
  BakeOptions options_;
  Solution solution_;
  std::vector<Pieces> root_pieces_;           // per polygon
  std::vector<std::vector<uint32_t>> links_;  // per surface, loaded from the store
  std::vector<bool> links_known_;
  bool links_found_ = false;  // findMutualLinks has run or the store had every list
  std::vector<char> enclosed_;  // per surface, with links_
  double min_size_ = 0.0;
  double injected_ = 0.0;
  size_t total_links_ = 0;
  size_t refined_interactions_ = 0;
  // --links all: each surface's refined interactions, kept after its first shot of a pass.
  std::vector<std::vector<ReceiverLinks>> kept_;
  std::vector<bool> kept_known_;
  size_t kept_count_ = 0, kept_bytes_ = 0;
  size_t mesh_byte_limit_ = std::numeric_limits<size_t>::max();
  bool mesh_frozen_ = false;
  size_t mesh_frozen_at_elements_ = 0;
  double direct_coarsening_ = 1.0;
  uint32_t shooter_surface_ = 0;  // the surface shooting now; read-only during a shot
  std::vector<Rgb> shooter_subtree_flux_;  // its subtreeUnshotFlux (not Haar); read-only during a shot
  // Checkpoint state: the pass being solved, the mesh size it began with, surfaces changed
  // since the last commit, and when that was.
  int pass_ = 0;
  size_t mesh_before_ = 0;
  std::vector<char> dirty_;
  std::chrono::steady_clock::time_point last_checkpoint_{};
  // After solution_ and dirty_, which it holds by reference.
  HierarchyPager pager_;
  std::shared_ptr<StoredHierarchyCache> output_cache_;
  mutable std::vector<double> unshot_scratch_;  // unshotOfEverySurface's, when no tallies are kept
  mutable Tallies tallies_;
  mutable std::vector<char> changed_;  // per surface: marked since the tallies counted it
};

size_t elementCount(const Solution& solution);

// The surfaces a ray's hit stands for: the side of the polygon it met, and the polygons lying
// over that place when the polygon is partly hidden under coplanar ones (repeats possible).
void appendSurfacesAt(const Solution& solution, const std::vector<Polygon>& polygons, const RayHit& hit,
                      std::vector<uint32_t>& out);

// The rays per axis of surfacesSeenFrom's grid (GatherScope::seen).
constexpr int kSeenRaysPerAxis = 64;

// What rays from x + eps·n over the hemisphere of n reach: the surfaces they hit (sorted, once
// each) and the box around their hit points (empty when every ray escapes).
struct SeenFromPoint {
  std::vector<uint32_t> surfaces;
  Vec3 box_min{std::numeric_limits<double>::infinity()};
  Vec3 box_max{-std::numeric_limits<double>::infinity()};
};
SeenFromPoint surfacesSeenFrom(const Solution& solution, const std::vector<Polygon>& polygons,
                               const Visibility& vis, const Vec3& x, const Vec3& n,
                               int rays_per_axis = kSeenRaysPerAxis);

// Irradiance (lux, RGB) at a point from the surfaces' radiosity and from the punctual lights:
// the `illuminance` query and the residual estimate share it.
struct IrradianceQuery {
  Vec3 x, n;  // the point and its unit normal
};
// At many points, in parallel: each surface's hierarchy is read once per 256 points, and one
// is held at a time (a paged bake's outputs); each point's value is the one it has alone.
std::vector<Rgb> gatherIrradianceAt(const Scene& scene, const std::vector<Polygon>& polygons,
                                    const Solution& solution, const Visibility& vis,
                                    std::span<const IrradianceQuery> queries, bool include_lights = true,
                                    GatherScope scope = GatherScope::seen);
Rgb gatherIrradiance(const Scene& scene, const std::vector<Polygon>& polygons,
                     const Solution& solution, const Visibility& vis, const Vec3& x,
                     const Vec3& n, bool include_lights = true, GatherScope scope = GatherScope::seen);

Rgb lightIrradianceUnshadowed(const PunctualLight& light, const Vec3& x, const Vec3& n);
Rgb punctualIrradiance(const PunctualLight& light, const Visibility& vis, const Vec3& x,
                       const Vec3& n);

// ‖B − E − KB‖ / ‖B‖ estimated on a deterministic sample of leaves.
double estimateResidual(const Scene& scene, const std::vector<Polygon>& polygons,
                        const Solution& solution, const Visibility& vis, size_t samples = 64);

}  // namespace rad
