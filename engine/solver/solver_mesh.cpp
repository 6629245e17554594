#include "engine/solver/solver_mesh.h"

#include "engine/solver/solver_checkpoint.h"

#include <numbers>
#include <string>

namespace rad {

SolverMesh::SolverMesh(const Scene& scene, const std::vector<Polygon>& polygons, const Visibility& visibility,
                       storage::ElementStore& store, const BakeOptions& options)
    : scene(scene), polygons(polygons), vis(visibility), store(store), options(options),
      pager(solution, polygons, store, dirty, options.meshCacheBytes()) {
  min_size = options.min_element_size > 0.0 ? options.min_element_size : scene.diagonal() / 400.0;
  solution.surface_of.assign(polygons.size(), {-1, -1});
  for (uint32_t pi = 0; pi < polygons.size(); ++pi) {
    const Polygon& p = polygons[pi];
    const Material& m = scene.materials[p.material];
    for (int side = 0; side < (m.double_sided ? 2 : 1); ++side) {
      Surface s;
      s.polygon = pi;
      s.back = side == 1;
      s.normal = side == 1 ? -p.normal : p.normal;
      s.reflectance = m.reflectance;
      s.exitance = std::numbers::pi * m.luminance;
      const Region& region = scene.regions.at(p.region);
      s.basis = region.basis.value_or(options.basis);
      s.lightmap = region.bake;
      s.tolerance = region.tolerance.value_or(options.oracle_tolerance);
      solution.surface_of[pi][side] = static_cast<int32_t>(solution.surfaces.size());
      solution.surfaces.push_back(s);
      SurfaceHierarchy h = makeHierarchy(p, s.basis);
      rad::resetToEmission(h, s.exitance);
      solution.hierarchies.push_back(std::move(h));
    }
    root_pieces.push_back(polygonPieces(p));
  }
  // Resumed, the checkpoint's hierarchies are the solution and these fresh roots stand in for
  // them until it is read: an eviction before then (a budget's cache limit is set first) must
  // drop a root, not put it over the refined hierarchy in the store.
  dirty.assign(solution.surfaces.size(), options.resume && hasSolverCheckpoint(store) ? 0 : 1);
  tallies.resize(solution.surfaces.size());
  if (options.links == LinkPolicy::all)
    for (const Surface& s : solution.surfaces)
      if (s.basis != BasisKind::haar)
        throw InputError("--links all keeps Haar kernels only: surfaces in the " + std::string(basisName(s.basis)) +
                         " basis need --links top or none");
  pager.adoptAll();
}

void SolverMesh::setSurfaceBasis(uint32_t surface, BasisKind basis) {
  Surface& s = solution.surfaces[surface];
  s.basis = basis;
  SurfaceHierarchy h = makeHierarchy(polygons[s.polygon], basis);
  rad::resetToEmission(h, s.exitance);
  solution.hierarchies[surface] = std::move(h);
  pager.adoptAll();
}

void SolverMesh::loadHierarchies() {
  if (pager.enabled()) {
    // Paged in as the solve asks for them; read once here for their counts (and to check them).
    pager.reloadFromStore();
    return;
  }
  for (uint32_t s = 0; s < solution.hierarchies.size(); ++s) {
    solution.hierarchies[s] = readStoredHierarchy(store, s, solution.surfaces[s].basis);
    dirty[s] = 0;  // as the store has it
  }
}

size_t SolverMesh::meshElements() const {
  if (tallies.live()) return tallies.elementTotal();
  size_t n = 0;
  for (uint32_t s = 0; s < solution.hierarchies.size(); ++s) n += pager.elementCount(s);
  return n;
}

void SolverMesh::measureFluxes(std::vector<Rgb>& irradiance_flux, Rgb& unshot) {
  const size_t n = solution.surfaces.size();
  irradiance_flux.resize(n);
  unshot = Rgb(0.0);
  for (uint32_t s = 0; s < n; ++s) {
    pager.pin(s);
    const Frame& frame = polygons[solution.surfaces[s].polygon].frame;
    irradiance_flux[s] = fieldFlux(solution.hierarchies[s], frame, Field::irradiance);
    unshot += unshotFlux(solution.hierarchies[s], frame);
    pager.release();
  }
}

size_t SolverMesh::meshBytes() const {
  size_t bytes = kept_link_bytes;
  for (uint32_t s = 0; s < solution.hierarchies.size(); ++s) bytes += pager.modelledBytes(s);
  return bytes;
}

void SolverMesh::recordMeshBudget(SolveStats& stats) const {
  stats.mesh_frozen_by_budget = mesh_frozen;
  stats.mesh_frozen_at_elements = mesh_frozen_at_elements;
  stats.direct_coarsening = direct_coarsening;
}

void SolverMesh::freezeMeshOverLimit() {
  if (mesh_frozen || mesh_byte_limit == std::numeric_limits<size_t>::max() || meshBytes() < mesh_byte_limit) return;
  mesh_frozen = true;
  mesh_frozen_at_elements = meshElements();
}

void SolverMesh::resetToEmission() {
  for (uint32_t s = 0; s < solution.surfaces.size(); ++s) {
    pager.pin(s);
    rad::resetToEmission(solution.hierarchies[s], solution.surfaces[s].exitance);
    // Marked after the change: a surface evicted before its turn came was put as it was.
    markDirty(s);
    pager.release();  // one at a time: the loop is serial, and a refined hierarchy may be large
  }
}

void SolverMesh::pageOutForOutputs() {
  if (!pager.enabled()) return;
  // The outputs read the hierarchies through a cache as large as the solve's.
  output_cache = pager.pageOutForReading(pager.limit());
  solution.paged_out = output_cache;
}

SolverMesh::ReceiverBlocks SolverMesh::receiverBlocks(const std::vector<uint32_t>& receivers) const {
  ReceiverBlocks blocks;
  for (size_t begin = 0; begin < receivers.size();) {
    const size_t end = pager.blockEnd(receivers, begin);
    blocks.push_back({begin, end});
    begin = end;
  }
  return blocks;
}

const std::vector<double>& SolverMesh::unshotOfEverySurface() const {
  if (tallies.live()) return tallies.unshotLumens();
  unshot_scratch_.resize(solution.surfaces.size());
  for (uint32_t s = 0; s < solution.surfaces.size(); ++s) unshot_scratch_[s] = pager.unshotLumens(s);
  return unshot_scratch_;
}

}  // namespace rad
