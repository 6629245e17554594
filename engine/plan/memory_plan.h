#pragma once
// How a memory budget is shared. `base` is measured once the scene, its ray-tracing index and
// the solver's starting mesh are in memory; a lightmap page (float RGB and a fill mask) and the
// outputs' working memory (the residual estimate, the atlas, the store's last commit: an eighth
// of the budget; and the glTF writer's index and source, which grow with the scene) are set aside;
// the store's cache and mapped window are its own; the rest is the mesh's (the paged solve's
// cache, or Solver::setMeshByteLimit), in whole MiB so that a few pages more or less
// measured in `base` rarely move where the mesh stops.
#include "engine/options.h"

#include <cstddef>
#include <string>

namespace rad {

inline constexpr size_t kMiB = size_t{1} << 20;

struct MemoryPlan {
  size_t budget = 0, base = 0, page = 0, outputs = 0, glb = 0, store = 0, mesh = 0;  // glb: in outputs
  int page_size = 0;
};

size_t budgetBytes(const BakeOptions& o);

// What the element store may keep in memory: its record cache and SQLite's mapped read window
// (mapped pages count as resident). Under a budget, a sixteenth of it each.
size_t storeCacheBytes(size_t budget);

// What the glTF writer holds for a scene of `triangles` read from a file of `source_file_bytes`.
size_t glbWriterBytes(size_t triangles, size_t source_file_bytes);

// The shares of the budget, given the measured `base`, the solver's starting mesh and the glTF
// writer's share. Throws InputError naming `scene_name` and the least budget that would do.
MemoryPlan planMemory(const std::string& scene_name, const BakeOptions& o, size_t base, size_t mesh_now,
                      size_t glb);

}  // namespace rad
