#pragma once
// An OpenVDB grid of the cells the scene's triangles touch (conservative rasterisation), walked by
// OpenVDB's DDA. Each cell knows its one polygon (or that several share it) and a triangle that
// spans it, if any: enough to answer a shadow query for certain in many cases (the hybrid's grid
// half), and to estimate it in all (the voxel component, the counterpart of the seed's z-buffer).
#include "engine/core/types.h"
#include "engine/scene/polygon.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace rad {

enum class VoxelVerdict { clear, blocked, uncertain };

// What a grid is built from.
struct VoxelGridInput {
  const std::vector<Triangle>& triangles;  // the scene's
  const std::vector<Polygon>& polygons;
  double scene_diagonal;
  double voxel_size;
  // The exact component's shadow-ray end offset (EmbreeScene::epsilon): the certain answers are
  // certain for rays cast with it.
  double epsilon;
};

// The grid itself, built by the OpenVDB module (engine/visibility/openvdb/). OpenVDB lives in a
// module of its own because loading libopenvdb.so costs about 27 MiB of resident memory (its
// symbol table, read whole by the dynamic linker) that every bake would pay, while only the voxel
// and hybrid visibility components use it: the plan loads it only for them (plan.voxel_grid).
class VoxelGridBackend {
 public:
  virtual ~VoxelGridBackend() = default;
  virtual bool estimateBlocked(const Vec3& a, const Vec3& b, double skip) const = 0;
  virtual VoxelVerdict classify(const Vec3& a, const Vec3& b) const = 0;
  virtual double voxelSize() const = 0;
  virtual uint64_t activeVoxels() const = 0;
  virtual uint64_t memoryBytes() const = 0;
  virtual bool certainTestsEnabled() const = 0;
};

// The module's one entry point, found by dlsym: C linkage for a plain name; a bad input throws
// InputError, as the engine's own code does.
inline constexpr const char* kVoxelGridModuleFile = "libradiosity_openvdb.so";
inline constexpr const char* kMakeVoxelGridSymbol = "rad_make_openvdb_voxel_grid";
using MakeVoxelGrid = void (*)(const VoxelGridInput& input, std::unique_ptr<VoxelGridBackend>& out);

class VoxelGrid {
 public:
  using Verdict = VoxelVerdict;

  // Loads the OpenVDB module (the first time in the process) and builds the grid; throws
  // std::runtime_error naming where it looked when the module cannot be loaded.
  VoxelGrid(const Scene& scene, const std::vector<Polygon>& polygons, double voxel_size, double epsilon);
  ~VoxelGrid();
  VoxelGrid(const VoxelGrid&) = delete;
  VoxelGrid& operator=(const VoxelGrid&) = delete;

  // The grid's own estimate of occluded(a, b), no ray cast: blocked by a cell whose one polygon's
  // plane the segment crosses there, or by a cell several polygons share farther than `skip` from
  // both ends (the ends' own corners); exact where classify() is sure.
  bool estimateBlocked(const Vec3& a, const Vec3& b, double skip) const { return grid_->estimateBlocked(a, b, skip); }
  // What Embree's occluded(a, b) answers, where the grid is sure: clear when every occupied cell
  // the segment crosses holds one polygon whose plane the segment stays clear of inside the cell;
  // blocked when the segment crosses, inside a cell, a triangle that spans the whole cell.
  Verdict classify(const Vec3& a, const Vec3& b) const { return grid_->classify(a, b); }

  double voxelSize() const { return grid_->voxelSize(); }
  uint64_t activeVoxels() const { return grid_->activeVoxels(); }
  uint64_t memoryBytes() const { return grid_->memoryBytes(); }
  // False when float rounding of the scene's coordinates is too coarse next to epsilon for the
  // certain tests to be certain: classify() then always answers uncertain.
  bool certainTestsEnabled() const { return grid_->certainTestsEnabled(); }

 private:
  std::shared_ptr<void> module_;  // declared first: the grid's code is the module's, so it goes first
  std::unique_ptr<VoxelGridBackend> grid_;
};

}  // namespace rad
