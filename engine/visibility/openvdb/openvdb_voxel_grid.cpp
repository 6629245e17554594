// The OpenVDB module (libradiosity_openvdb.so): the voxel grid's implementation, loaded by
// VoxelGrid (engine/visibility/voxel_grid.cpp) only when a bake needs the grid.
#include "engine/visibility/voxel_grid.h"

#include <openvdb/math/DDA.h>
#include <openvdb/math/Proximity.h>
#include <openvdb/math/Ray.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace rad {
namespace {

using RayT = openvdb::math::Ray<double>;
using OwnerGrid = openvdb::Int32Grid;
using openvdb::Coord;

// Accessors that do not register with the tree: registration takes a lock per query, and the
// trees are never changed once built.
using ConstAccessor = openvdb::tree::ValueAccessor<const OwnerGrid::TreeType, false>;

// Owner values: the polygon index, or kMixed for a cell touched by the triangles of more than one
// polygon; kSpanned is or-ed in where a triangle spans the cell (its index is in the spanning grid).
constexpr int32_t kMixed = 0x3fffffff;
constexpr int32_t kSpanned = 0x40000000;

// About 4 GiB of cells: 2^28 cells in 8³ leaves of 4-byte values, twice.
constexpr double kMaxCells = 268435456.0;

openvdb::Vec3d toVdb(const Vec3& v) { return {v.x, v.y, v.z}; }

// n·x = d; `margin` bounds how far the polygon's triangles (as Embree stores them, in float) lie
// off this plane.
struct Plane {
  Vec3 n{0.0};
  double d = 0.0;
  double margin = 0.0;
};

struct TriangleData {
  std::array<Vec3, 3> p{};
  Vec3 n{0.0};  // unit, or zero for a degenerate triangle
  double d = 0.0;
};

TriangleData triangleData(const Triangle& t) {
  TriangleData out;
  out.p = t.p;
  const Vec3 c = glm::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]);
  const double len = glm::length(c);
  if (len > 0.0 && std::isfinite(len)) {
    out.n = c / len;
    out.d = glm::dot(out.n, t.p[0]);
  }
  return out;
}

double distanceToTriangle(const TriangleData& t, const Vec3& x) {
  openvdb::Vec3d uvw;
  const openvdb::Vec3d c =
      openvdb::math::closestPointOnTriangleToPoint(toVdb(t.p[0]), toVdb(t.p[1]), toVdb(t.p[2]), toVdb(x), uvw);
  return (c - toVdb(x)).length();
}

// Calls visit(ijk, lower corner) for every cell [i h, (i+1) h)³ that the triangle may touch once
// the cell is grown by `pad` on every side: a superset of the cells it touches (conservative
// rasterisation). Columns run along the normal's dominant axis, so the work follows the area.
template <class Visit>
void forEachTouchedCell(const TriangleData& t, double h, double pad, Visit&& visit) {
  const Vec3 lo = glm::min(glm::min(t.p[0], t.p[1]), t.p[2]) - pad;
  const Vec3 hi = glm::max(glm::max(t.p[0], t.p[1]), t.p[2]) + pad;
  const bool flat = glm::length(t.n) > 0.0;
  const Vec3 an = glm::abs(t.n);
  const int k = !flat ? 2 : (an.x >= an.y && an.x >= an.z) ? 0 : (an.y >= an.z ? 1 : 2);
  const int a = (k + 1) % 3, b = (k + 2) % 3;
  const double half = 0.5 * h + pad;
  const double plane_reach = half * (an.x + an.y + an.z);
  const double sphere = half * std::sqrt(3.0);
  const auto cell = [h](double x) { return static_cast<int>(std::floor(x / h)); };
  for (int ia = cell(lo[a]); ia <= cell(hi[a]); ++ia)
    for (int ib = cell(lo[b]); ib <= cell(hi[b]); ++ib) {
      double kmin = lo[k], kmax = hi[k];
      if (flat) {
        // The plane's extent along k over the grown column: its extremes lie at the corners.
        kmin = std::numeric_limits<double>::infinity();
        kmax = -kmin;
        for (const double xa : {ia * h - pad, (ia + 1) * h + pad})
          for (const double xb : {ib * h - pad, (ib + 1) * h + pad}) {
            const double xk = (t.d - t.n[a] * xa - t.n[b] * xb) / t.n[k];
            kmin = std::min(kmin, xk);
            kmax = std::max(kmax, xk);
          }
        kmin = std::max(kmin, lo[k]);
        kmax = std::min(kmax, hi[k]);
      }
      for (int ik = cell(kmin - pad); ik <= cell(kmax + pad); ++ik) {
        Coord ijk;
        ijk[a] = ia;
        ijk[b] = ib;
        ijk[k] = ik;
        const Vec3 corner(ijk[0] * h, ijk[1] * h, ijk[2] * h);
        const Vec3 centre = corner + 0.5 * h;
        if (flat && std::abs(glm::dot(t.n, centre) - t.d) > plane_reach) continue;
        if (distanceToTriangle(t, centre) > sphere) continue;
        visit(ijk, corner);
      }
    }
}

// True when the triangle spans the box completely: the box's shadow on the triangle's plane lies
// inside the triangle, at least `margin` from its edges. Then any segment that crosses the plane
// inside the box crosses the triangle.
bool spansBox(const TriangleData& t, const Vec3& lo, const Vec3& hi, double margin) {
  if (glm::length(t.n) == 0.0) return false;
  std::array<Vec3, 3> inward{};
  for (int e = 0; e < 3; ++e) {
    const Vec3 edge = t.p[(e + 1) % 3] - t.p[e];
    inward[e] = glm::cross(t.n, edge) / glm::length(edge);
  }
  for (int c = 0; c < 8; ++c) {
    const Vec3 x((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
    const Vec3 q = x - (glm::dot(t.n, x) - t.d) * t.n;
    for (int e = 0; e < 3; ++e)
      if (glm::dot(inward[e], q - t.p[e]) < margin) return false;
  }
  return true;
}

// What one occupied cell says about the segment's stretch [t_enter, t_exit] inside it.
enum class CellVerdict {
  clear,    // the cell's one polygon lies on one side of the stretch
  blocked,  // the stretch crosses a triangle that spans the cell: Embree hits it
  crossed,  // the stretch crosses the plane of the cell's one polygon, which may not reach there
  mixed,    // several polygons share the cell
};

struct Grid {
  double h = 1.0;
  double epsilon = 0.0;
  // Bound on how far Embree's float vertices and rays lie from their double counterparts.
  double slack = 0.0;
  // Cells are grown by `pad` for rasterisation and for the spanning test: more than the float
  // slack, so a touch Embree could see is never missed.
  double pad = 0.0;
  // A cell's stretch of segment is widened by `tau` at both ends against the DDA's rounding.
  double tau = 0.0;
  std::vector<Plane> planes;            // per polygon
  std::vector<TriangleData> triangles;  // per scene triangle
  OwnerGrid::Ptr owner;                 // active: occupied; value: polygon index or kMixed
  OwnerGrid::Ptr spanning;              // active: a triangle spans the cell; value: its index
  // One cell per leaf of `owner` (8³ cells): the polygon all its occupied cells share, or kMixed.
  OwnerGrid::Ptr leaf_owner;
  // The occupied cells' bounds in cell space, one cell wider on every side; walks are clipped to
  // it (a ray towards the sky or the sun runs far past the scene).
  openvdb::math::BBox<openvdb::Vec3d> bounds;
  bool empty = true;

  template <class SkipLeaf, class Visit>
  void walkOccupiedCells(const Vec3& origin, const Vec3& dir, double t0, double t1, SkipLeaf&& skip_leaf,
                         Visit&& visit) const;
  // True when the stretch [t_enter, t_exit] stays on one side of the polygon's plane, clear of its
  // triangles (and of the triangles' float copies in Embree).
  bool clearOfPolygon(const Vec3& a, const Vec3& dir, int32_t polygon, double t_enter, double t_exit) const;

  // One segment's walk: its ends, and the stretch where a certain block may be claimed.
  struct CellWalk {
    Vec3 a;
    Vec3 dir;
    double length;
    double block_lo, block_hi;
    ConstAccessor spanning;
  };
  CellWalk cellWalk(const Vec3& a, const Vec3& b) const;
  CellVerdict judgeCell(const CellWalk& w, const Coord& ijk, int32_t owner, double t_enter, double t_exit) const;
};

// Calls visit(ijk, owner, t_enter, t_exit) for each occupied cell the ray origin + t·dir crosses
// for t in [t0, t1], in order, until visit returns false. Two OpenVDB DDAs: one over the tree's
// leaf nodes skips empty space and the leaves skip_leaf(leaf owner, t_enter, t_exit) passes over,
// one over the cells of each other leaf.
template <class SkipLeaf, class Visit>
void Grid::walkOccupiedCells(const Vec3& origin, const Vec3& dir, double t0, double t1,
                                        SkipLeaf&& skip_leaf, Visit&& visit) const {
  if (!(t1 > t0) || empty) return;
  // Cell space: cell i spans [i, i+1), as the DDA counts; t stays in metres.
  RayT ray(toVdb(origin / h), toVdb(dir / h), t0, t1);
  if (!ray.clip(bounds)) return;
  t0 = ray.t0();
  t1 = ray.t1();
  ConstAccessor acc(owner->tree());
  ConstAccessor leaf_acc(leaf_owner->tree());
  openvdb::math::DDA<RayT, OwnerGrid::TreeType::LeafNodeType::LOG2DIM> block(ray, t0, t1);
  constexpr int32_t kLeafMask = ~static_cast<int32_t>(OwnerGrid::TreeType::LeafNodeType::DIM - 1);
  do {
    const auto* leaf = acc.probeConstLeaf(block.voxel());
    if (!leaf) continue;
    const Coord& o = leaf->origin();
    constexpr int kLog2 = OwnerGrid::TreeType::LeafNodeType::LOG2DIM;
    if (skip_leaf(leaf_acc.getValue(Coord(o.x() >> kLog2, o.y() >> kLog2, o.z() >> kLog2)), block.time(), block.next()))
      continue;
    const auto& mask = leaf->getValueMask();
    const int32_t* values = leaf->buffer().data();
    openvdb::math::DDA<RayT, 0> cell(ray, block.time(), block.next());
    do {
      const Coord& ijk = cell.voxel();
      int32_t value = 0;
      // The leaf answers directly; a cell just outside it (rounding at the block's face) asks the tree.
      bool on = false;
      if ((ijk & kLeafMask) == leaf->origin()) {
        const openvdb::Index offset = OwnerGrid::TreeType::LeafNodeType::coordToOffset(ijk);
        on = mask.isOn(offset);
        if (on) value = values[offset];
      } else {
        on = acc.probeValue(ijk, value);
      }
      if (on && !visit(ijk, value, cell.time(), cell.next())) return;
    } while (cell.step());
  } while (block.step());
}

void buildGrid(const VoxelGridInput& in, Grid& g) {
  const auto& polygons = in.polygons;
  const auto& scene_triangles = in.triangles;
  const double voxel_size = in.voxel_size;
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size))
    throw InputError("voxel_size: " + std::to_string(voxel_size) + " m is not a positive length");
  double area = 0.0;
  for (const auto& poly : polygons) area += poly.area;
  // Each square h × h of surface touches about two cells: refuse a size that would fill memory.
  const double cells = 2.0 * area / (voxel_size * voxel_size);
  if (cells > kMaxCells)
    throw InputError("voxel_size: " + std::to_string(voxel_size) + " m gives about " + std::to_string(cells) +
                     " cells over the scene's " + std::to_string(area) + " m² of surface (at most " +
                     std::to_string(kMaxCells) + ")");
  openvdb::initialize();
  g.h = voxel_size;
  g.epsilon = in.epsilon;
  double max_abs = 0.0;
  for (const auto& t : scene_triangles)
    for (const auto& p : t.p) max_abs = std::max({max_abs, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  // Float keeps 24 bits: vertices, ray origins and directions each round by 2^-24 relative.
  g.slack = 8.0 * std::ldexp(1.0, -24) * (max_abs + in.scene_diagonal);
  g.pad = 1e-3 * g.h + 4.0 * g.slack;
  g.tau = 2.0 * g.slack;

  g.triangles.resize(scene_triangles.size());
  for (size_t i = 0; i < scene_triangles.size(); ++i) g.triangles[i] = triangleData(scene_triangles[i]);
  if (polygons.size() >= static_cast<size_t>(kMixed))
    throw InputError("voxel grid: " + std::to_string(polygons.size()) + " polygons are more than its cells can name");
  g.planes.reserve(polygons.size());
  for (const auto& poly : polygons) {
    double off = 0.0;
    for (const uint32_t ti : poly.triangles)
      for (const auto& p : scene_triangles[ti].p) off = std::max(off, std::abs(glm::dot(poly.normal, p) - poly.plane_d));
    g.planes.push_back({poly.normal, poly.plane_d, off + 2.0 * g.slack});
  }

  g.owner = OwnerGrid::create(-1);
  g.spanning = OwnerGrid::create(-1);
  // The grid's own transform puts cell centres at (i + ½) h, matching the cells [i h, (i+1) h).
  auto xform = openvdb::math::Transform::createLinearTransform(g.h);
  xform->postTranslate(openvdb::Vec3d(0.5 * g.h));
  g.owner->setTransform(xform);
  g.spanning->setTransform(xform->copy());
  g.owner->setName("occupancy");
  g.spanning->setName("spanning_triangle");
  auto owner = g.owner->getAccessor();
  auto spanning = g.spanning->getAccessor();
  for (uint32_t pi = 0; pi < polygons.size(); ++pi)
    for (const uint32_t ti : polygons[pi].triangles) {
      const TriangleData& t = g.triangles[ti];
      forEachTouchedCell(t, g.h, g.pad, [&](const Coord& ijk, const Vec3& corner) {
        int32_t value = 0;
        if (!owner.probeValue(ijk, value)) value = static_cast<int32_t>(pi);
        else if ((value & ~kSpanned) != static_cast<int32_t>(pi)) value = kMixed | (value & kSpanned);
        if (!(value & kSpanned) && spansBox(t, corner - g.pad, corner + g.h + g.pad, g.pad)) {
          spanning.setValueOn(ijk, static_cast<int32_t>(ti));
          value |= kSpanned;
        }
        owner.setValueOn(ijk, value);
      });
    }
  g.leaf_owner = OwnerGrid::create(kMixed);
  auto leaf_owner = g.leaf_owner->getAccessor();
  constexpr int kLog2 = OwnerGrid::TreeType::LeafNodeType::LOG2DIM;
  for (auto leaf = g.owner->tree().cbeginLeaf(); leaf; ++leaf) {
    int32_t common = -1;
    for (auto v = leaf->cbeginValueOn(); v; ++v) {
      const int32_t polygon = *v & ~kSpanned;
      common = common == -1 || common == polygon ? polygon : kMixed;
    }
    const Coord& o = leaf->origin();
    leaf_owner.setValueOn(Coord(o.x() >> kLog2, o.y() >> kLog2, o.z() >> kLog2), common);
  }
  const openvdb::CoordBBox occupied = g.owner->evalActiveVoxelBoundingBox();
  g.empty = g.owner->activeVoxelCount() == 0;
  g.bounds = {occupied.min().asVec3d() - 1.0, occupied.max().asVec3d() + 2.0};
}

CellVerdict Grid::judgeCell(const CellWalk& w, const Coord& ijk, int32_t owner, double t_enter,
                                       double t_exit) const {
  const double t0 = t_enter - tau, t1 = t_exit + tau;
  const Vec3 p0 = w.a + t0 * w.dir, p1 = w.a + t1 * w.dir;
  int32_t tri = 0;
  if ((owner & kSpanned) && t0 >= w.block_lo && t1 <= w.block_hi && w.spanning.probeValue(ijk, tri)) {
    const TriangleData& t = triangles[static_cast<size_t>(tri)];
    const double s0 = glm::dot(t.n, p0) - t.d, s1 = glm::dot(t.n, p1) - t.d;
    const double m = 2.0 * slack;
    if ((s0 > m && s1 < -m) || (s0 < -m && s1 > m)) return CellVerdict::blocked;
  }
  const int32_t polygon = owner & ~kSpanned;
  if (polygon == kMixed) return CellVerdict::mixed;
  return clearOfPolygon(w.a, w.dir, polygon, t_enter, t_exit) ? CellVerdict::clear : CellVerdict::crossed;
}

bool Grid::clearOfPolygon(const Vec3& a, const Vec3& dir, int32_t polygon, double t_enter,
                                     double t_exit) const {
  const Plane& plane = planes[static_cast<size_t>(polygon)];
  const double s0 = glm::dot(plane.n, a + (t_enter - tau) * dir) - plane.d;
  const double s1 = glm::dot(plane.n, a + (t_exit + tau) * dir) - plane.d;
  return std::min(s0, s1) > plane.margin || std::max(s0, s1) < -plane.margin;
}

Grid::CellWalk Grid::cellWalk(const Vec3& a, const Vec3& b) const {
  const double length = glm::length(b - a);
  // Embree looks for hits with t in [epsilon, length - epsilon]: the walk covers more (a hit
  // Embree could see is never missed), a certain block lies well inside.
  return {a,
          (b - a) / length,
          length,
          epsilon + tau + slack,
          length - epsilon - tau - slack,
          ConstAccessor(spanning->tree())};
}

class OpenVdbVoxelGrid final : public VoxelGridBackend {
 public:
  explicit OpenVdbVoxelGrid(const VoxelGridInput& in) { buildGrid(in, g_); }

  VoxelVerdict classify(const Vec3& a, const Vec3& b) const override;
  bool estimateBlocked(const Vec3& a, const Vec3& b, double skip) const override;
  double voxelSize() const override { return g_.h; }
  uint64_t activeVoxels() const override { return g_.owner->activeVoxelCount(); }
  uint64_t memoryBytes() const override {
    return g_.owner->memUsage() + g_.spanning->memUsage() + g_.triangles.size() * sizeof(TriangleData) +
           g_.planes.size() * sizeof(Plane);
  }
  bool certainTestsEnabled() const override { return g_.slack < 0.1 * g_.epsilon; }

 private:
  Grid g_;
};

VoxelVerdict OpenVdbVoxelGrid::classify(const Vec3& a, const Vec3& b) const {
  if (!certainTestsEnabled()) return VoxelVerdict::uncertain;
  const Grid& g = g_;
  if (!(glm::length(b - a) > 2.0 * g.epsilon)) return VoxelVerdict::clear;  // EmbreeScene::occluded's answer
  const Grid::CellWalk w = g.cellWalk(a, b);
  // A leaf of one polygon whose plane the segment stays clear of holds only clear cells.
  const auto skipClearLeaf = [&](int32_t polygon, double t_enter, double t_exit) {
    return polygon != kMixed && g.clearOfPolygon(a, w.dir, polygon, t_enter, t_exit);
  };
  bool uncertain = false;
  bool blocked = false;
  g.walkOccupiedCells(a, w.dir, 0.5 * g.epsilon, w.length - 0.5 * g.epsilon, skipClearLeaf,
                      [&](const Coord& ijk, int32_t owner, double t_enter, double t_exit) {
    const CellVerdict v = g.judgeCell(w, ijk, owner, t_enter, t_exit);
    blocked = v == CellVerdict::blocked;
    uncertain = uncertain || v != CellVerdict::clear;
    // Stop at the first uncertain cell too: a certain block farther on would spare the Embree
    // ray, but walking on to find it costs more than the ray.
    return !blocked && !uncertain;
  });
  if (blocked) return VoxelVerdict::blocked;
  return uncertain ? VoxelVerdict::uncertain : VoxelVerdict::clear;
}

bool OpenVdbVoxelGrid::estimateBlocked(const Vec3& a, const Vec3& b, double skip) const {
  const Grid& g = g_;
  if (!(glm::length(b - a) > 2.0 * g.epsilon)) return false;
  const Grid::CellWalk w = g.cellWalk(a, b);
  // A leaf of one polygon whose plane the segment stays clear of holds only clear cells.
  const auto skipClearLeaf = [&](int32_t polygon, double t_enter, double t_exit) {
    return polygon != kMixed && g.clearOfPolygon(a, w.dir, polygon, t_enter, t_exit);
  };
  bool blocked = false;
  g.walkOccupiedCells(a, w.dir, 0.5 * g.epsilon, w.length - 0.5 * g.epsilon, skipClearLeaf,
                      [&](const Coord& ijk, int32_t owner, double t_enter, double t_exit) {
    switch (g.judgeCell(w, ijk, owner, t_enter, t_exit)) {
      case CellVerdict::clear:
        break;
      case CellVerdict::blocked:
      case CellVerdict::crossed:
        blocked = true;
        break;
      case CellVerdict::mixed:
        // Corners and edges: the cells around the ends hold their own surfaces' neighbours.
        blocked = t_exit > skip && t_enter < w.length - skip;
        break;
    }
    return !blocked;
  });
  return blocked;
}

}  // namespace
}  // namespace rad

extern "C" __attribute__((visibility("default"))) void rad_make_openvdb_voxel_grid(
    const rad::VoxelGridInput& input, std::unique_ptr<rad::VoxelGridBackend>& out) {
  out = std::make_unique<rad::OpenVdbVoxelGrid>(input);
}
