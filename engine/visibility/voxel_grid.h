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

class VoxelGrid {
 public:
  enum class Verdict { clear, blocked, uncertain };

  // `epsilon` is the exact component's shadow-ray end offset (EmbreeScene::epsilon): the
  // certain answers are certain for rays cast with it.
  VoxelGrid(const Scene& scene, const std::vector<Polygon>& polygons, double voxel_size, double epsilon);
  ~VoxelGrid();
  VoxelGrid(const VoxelGrid&) = delete;
  VoxelGrid& operator=(const VoxelGrid&) = delete;

  // The grid's own estimate of occluded(a, b), no ray cast: blocked by a cell whose one polygon's
  // plane the segment crosses there, or by a cell several polygons share farther than `skip` from
  // both ends (the ends' own corners); exact where classify() is sure.
  bool estimateBlocked(const Vec3& a, const Vec3& b, double skip) const;
  // What Embree's occluded(a, b) answers, where the grid is sure: clear when every occupied cell
  // the segment crosses holds one polygon whose plane the segment stays clear of inside the cell;
  // blocked when the segment crosses, inside a cell, a triangle that spans the whole cell.
  Verdict classify(const Vec3& a, const Vec3& b) const;

  double voxelSize() const;
  uint64_t activeVoxels() const;
  uint64_t memoryBytes() const;
  // False when float rounding of the scene's coordinates is too coarse next to epsilon for the
  // certain tests to be certain: classify() then always answers uncertain.
  bool certainTestsEnabled() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rad
