#include "engine/plan/memory_plan.h"

#include "engine/core/types.h"

namespace rad {
namespace {

size_t lightmapPageBytes(int size) { return size_t(size) * size * (3 * sizeof(float) + 1); }

// What the outputs hold beyond an eighth of the budget: the glb writer's index of the triangles
// (12 to 20 B each: which polygon, which output primitive), the atlas's charts (24 B a surface),
// and the source re-read for what the output keeps of it (its file's bytes, twice while tinygltf
// parses them); the vertices are streamed to the file. Checked on the generated buildings at their
// least budgets (the MemoryBudget tests).
constexpr size_t kGlbWriterBytesPerTriangle = 64;
// The preview's float image and the false-colour preview's lux beside it (512 wide, up to 512
// high at the usual aspects): more than an eighth of a small budget. Without them the least
// budget of a small building (18 MiB) peaked at 20.7 MiB, in the lightmap stage and the report's
// pictures.
constexpr size_t kPreviewBytes = size_t{512} * 512 * (3 * sizeof(float) + sizeof(float));

// The shares of a budget of `budget` bytes, before the mesh's.
MemoryPlan memorySharesOf(size_t budget, const BakeOptions& o, size_t base, size_t glb) {
  MemoryPlan m;
  m.budget = budget;
  m.base = base;
  // A page takes at most an eighth of the budget (down to 256 × 256): more, smaller pages.
  m.page_size = o.lightmap_page_size;
  while (m.page_size > 256 && lightmapPageBytes(m.page_size) > budget / 8) m.page_size /= 2;
  m.page = lightmapPageBytes(m.page_size);
  m.glb = glb;
  m.outputs = budget / 8 + m.glb + kPreviewBytes;
  m.store = o.checkpoint_interval_s > 0.0 ? 2 * storeCacheBytes(budget) : 0;
  return m;
}

// The least mesh share of a paged solve: the cache holds at least the hierarchies a shot pins
// (the shooter and each thread's receiver), beyond its limit if need be; the rest is the store's.
constexpr size_t kLeastMeshCacheBytes = size_t{1} << 20;

// What the budget must hold besides the mesh's growth: room for at least twice the starting mesh,
// or, paged, the least cache (the starting mesh, counted in `base`, goes out to the store as the
// solve's hierarchies come in, and they reuse its memory).
size_t memoryNeeded(const MemoryPlan& m, size_t mesh_now, bool paged) {
  return m.base + m.page + m.outputs + m.store + (paged ? kLeastMeshCacheBytes : 2 * mesh_now);
}

}  // namespace

size_t budgetBytes(const BakeOptions& o) { return static_cast<size_t>(o.memory_budget_mib * double(kMiB)); }

size_t storeCacheBytes(size_t budget) { return budget > 0 ? budget / 16 : size_t{64} << 20; }

size_t glbWriterBytes(size_t triangles, size_t source_file_bytes) {
  return kGlbWriterBytesPerTriangle * triangles + 2 * source_file_bytes;
}

MemoryPlan planMemory(const std::string& scene_name, const BakeOptions& o, size_t base, size_t mesh_now,
                      size_t glb) {
  MemoryPlan m = memorySharesOf(budgetBytes(o), o, base, glb);
  const bool paged = o.pagedUnderBudget();
  if (m.budget < memoryNeeded(m, mesh_now, paged)) {
    // The smallest budget, in whole MiB, that holds its own shares (they grow with it).
    size_t least = base / kMiB + 1;
    while (least * kMiB < memoryNeeded(memorySharesOf(least * kMiB, o, base, glb), mesh_now, paged)) ++least;
    const auto mib = [](size_t bytes) { return std::to_string((bytes + kMiB - 1) / kMiB); };
    throw InputError(scene_name + ": a memory budget of " + mib(m.budget) + " MiB is too small: the scene, its "
                     "ray-tracing index and the solver's starting mesh take " + mib(base) + " MiB and a " +
                     std::to_string(m.page_size) + "² lightmap page " + mib(m.page) +
                     " MiB; this bake needs at least " + std::to_string(least) + " MiB");
  }
  const size_t share = m.budget - base - m.page - m.outputs - m.store;
  // An in-memory store (no checkpoints) holds a copy of every hierarchy's record besides the
  // hierarchy itself, which meshBytes counts twice (the vectors' spare capacity).
  m.mesh = (o.checkpoint_interval_s > 0.0 ? share : share / 3 * 2) / kMiB * kMiB;
  return m;
}

}  // namespace rad
