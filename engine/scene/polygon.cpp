// Coplanar merge: triangles → planar polygons with holes, each with its minimal bounding
// rectangle as frame.
#include "engine/scene/polygon.h"

#include "engine/kernel/clip.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>
#include <unordered_map>
#include <utility>

namespace rad {

Vec2 Frame::local(const Vec3& x) const {
  // Least squares on the frame's plane: the normal equations of s·u + t·v ≈ x − origin,
  // which is the orthogonal projection onto the plane followed by the exact 2×2 solve.
  const Vec3 r = x - origin;
  const double uu = glm::dot(u, u), uv = glm::dot(u, v), vv = glm::dot(v, v);
  const double ru = glm::dot(r, u), rv = glm::dot(r, v);
  const double det = uu * vv - uv * uv;
  if (!(det > 0.0)) return Vec2(0.0);
  return Vec2((ru * vv - rv * uv) / det, (rv * uu - ru * uv) / det);
}

namespace {

// Zero area relative to the triangle's size (collinear vertices, a repeated vertex): its normal is
// 0/0. The importer drops such triangles (the same test in gltf_primitives.cpp); scenes built in
// code reach the merge with them, and one as a seed would give its polygon a NaN plane, while as a
// candidate its NaN normal would pass the coplanarity test. It adds no area, so it is skipped.
bool hasNoArea(const Triangle& t) {
  const Vec3 e0 = t.p[1] - t.p[0], e1 = t.p[2] - t.p[0], e2 = t.p[2] - t.p[1];
  const double longest2 = std::max({glm::dot(e0, e0), glm::dot(e1, e1), glm::dot(e2, e2)});
  return !(glm::length(glm::cross(e0, e1)) > 1e-12 * longest2);
}

// ---------------------------------------------------------------------------------------
// Welding: one id per position, within the tolerance.

struct CellKey {
  int64_t x, y, z;
  bool operator==(const CellKey&) const = default;
};

struct CellHash {
  size_t operator()(const CellKey& k) const {
    uint64_t h = static_cast<uint64_t>(k.x) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<uint64_t>(k.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= static_cast<uint64_t>(k.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return static_cast<size_t>(h);
  }
};

// Grid of cells as large as the tolerance: any point within the tolerance of a welded
// vertex lies in one of the 27 cells around it, so values straddling a cell boundary
// still weld (plain rounding would split them).
class VertexWelder {
 public:
  explicit VertexWelder(double tolerance) : cell_(tolerance > 0.0 ? tolerance : 1e-300), tol2_(tolerance * tolerance) {}

  uint32_t weld(const Vec3& p) {
    const CellKey home = cellOf(p);
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find({home.x + dx, home.y + dy, home.z + dz});
          if (it == cells_.end()) continue;
          for (const uint32_t id : it->second) {
            const Vec3 d = positions_[id] - p;
            if (glm::dot(d, d) <= tol2_) return id;
          }
        }
    const auto id = static_cast<uint32_t>(positions_.size());
    positions_.push_back(p);
    cells_[home].push_back(id);
    return id;
  }

  const std::vector<Vec3>& positions() const { return positions_; }

 private:
  CellKey cellOf(const Vec3& p) const {
    // Clamped so that far-away coordinates with a tiny tolerance cannot overflow.
    constexpr double kLimit = 4e18;
    const auto axis = [&](double x) {
      return static_cast<int64_t>(std::clamp(std::floor(x / cell_), -kLimit, kLimit));
    };
    return {axis(p.x), axis(p.y), axis(p.z)};
  }

  double cell_;
  double tol2_;
  std::vector<Vec3> positions_;
  std::unordered_map<CellKey, std::vector<uint32_t>, CellHash> cells_;
};

using Corners = std::array<uint32_t, 3>;  // welded vertex ids of one triangle

struct Edge {
  uint32_t a, b;  // a < b
  uint32_t triangle;
  auto operator<=>(const Edge&) const = default;
};

Edge undirected(uint32_t a, uint32_t b, uint32_t triangle) { return {std::min(a, b), std::max(a, b), triangle}; }

// Every edge of every triangle, sorted so that triangles sharing an edge are neighbours.
std::vector<Edge> sortedEdges(const std::vector<Corners>& corners) {
  std::vector<Edge> edges;
  edges.reserve(corners.size() * 3);
  for (uint32_t t = 0; t < corners.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = corners[t][static_cast<size_t>(k)], b = corners[t][static_cast<size_t>((k + 1) % 3)];
      if (a != b) edges.push_back(undirected(a, b, t));
    }
  std::sort(edges.begin(), edges.end());
  return edges;
}

// ---------------------------------------------------------------------------------------
// Growing one polygon.

struct Plane {
  Vec3 normal;
  double d;
};

class PolygonGrower {
 public:
  PolygonGrower(const Scene& scene, const std::vector<Corners>& corners, const std::vector<Edge>& edges,
                const MergeOptions& options, double distance)
      : scene_(scene), corners_(corners), edges_(edges), angle_tol_(options.angle_tolerance),
        distance_(distance), assigned_(scene.triangles.size(), false) {
    // A triangle of no area joins no polygon and seeds none.
    for (size_t t = 0; t < scene.triangles.size(); ++t) assigned_[t] = hasNoArea(scene.triangles[t]);
  }

  bool assigned(uint32_t t) const { return assigned_[t]; }

  // Breadth-first from the seed; every candidate is tested against the seed's plane (not
  // its neighbour's), so a finely tessellated curved surface cannot creep along.
  std::vector<uint32_t> grow(uint32_t seed) {
    const Triangle& s = scene_.triangles[seed];
    const Plane plane{s.normal(), glm::dot(s.normal(), s.p[0])};
    std::vector<uint32_t> members{seed};
    assigned_[seed] = true;
    std::queue<uint32_t> frontier;
    frontier.push(seed);
    while (!frontier.empty()) {
      const uint32_t t = frontier.front();
      frontier.pop();
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = corners_[t][static_cast<size_t>(k)], b = corners_[t][static_cast<size_t>((k + 1) % 3)];
        if (a == b) continue;
        const Edge key = undirected(a, b, 0);
        for (auto it = std::lower_bound(edges_.begin(), edges_.end(), key);
             it != edges_.end() && it->a == key.a && it->b == key.b; ++it) {
          const uint32_t c = it->triangle;
          if (assigned_[c] || !fits(c, s, plane)) continue;
          assigned_[c] = true;
          members.push_back(c);
          frontier.push(c);
        }
      }
    }
    std::sort(members.begin(), members.end());
    return members;
  }

 private:
  bool fits(uint32_t candidate, const Triangle& seed, const Plane& plane) const {
    const Triangle& t = scene_.triangles[candidate];
    // Regions differ in tolerance, basis or lightmap: a polygon must lie in one.
    if (t.material != seed.material || t.region != seed.region) return false;
    if (1.0 - glm::dot(t.normal(), plane.normal) > angle_tol_) return false;  // also rejects the back face
    return std::all_of(t.p.begin(), t.p.end(),
                       [&](const Vec3& p) { return std::abs(glm::dot(plane.normal, p) - plane.d) <= distance_; });
  }

  const Scene& scene_;
  const std::vector<Corners>& corners_;
  const std::vector<Edge>& edges_;
  const double angle_tol_;
  const double distance_;
  std::vector<bool> assigned_;
};

// ---------------------------------------------------------------------------------------
// Boundary loops.

// Directed edges used once inside the polygon, chained into closed loops. Triangles are
// counter-clockwise from the front, so outer loops run counter-clockwise and holes clockwise.
std::vector<std::vector<Vec3>> boundaryLoops(const std::vector<uint32_t>& members, const std::vector<Corners>& corners,
                                             const std::vector<Vec3>& welded) {
  std::vector<std::pair<uint32_t, uint32_t>> directed;
  std::vector<Edge> undirectedEdges;
  for (const uint32_t t : members)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = corners[t][static_cast<size_t>(k)], b = corners[t][static_cast<size_t>((k + 1) % 3)];
      if (a == b) continue;
      directed.emplace_back(a, b);
      undirectedEdges.push_back(undirected(a, b, 0));
    }
  std::sort(undirectedEdges.begin(), undirectedEdges.end());
  const auto usedOnce = [&](uint32_t a, uint32_t b) {
    const Edge key = undirected(a, b, 0);
    const auto range = std::equal_range(undirectedEdges.begin(), undirectedEdges.end(), key);
    return range.second - range.first == 1;
  };

  std::vector<std::pair<uint32_t, uint32_t>> boundary;
  for (const auto& e : directed)
    if (usedOnce(e.first, e.second)) boundary.push_back(e);
  std::unordered_map<uint32_t, std::vector<size_t>> outgoing;  // vertex → boundary edges leaving it
  for (size_t i = 0; i < boundary.size(); ++i) outgoing[boundary[i].first].push_back(i);

  std::vector<bool> used(boundary.size(), false);
  std::vector<std::vector<Vec3>> loops;
  for (size_t start = 0; start < boundary.size(); ++start) {
    if (used[start]) continue;
    std::vector<Vec3> loop;
    size_t e = start;
    while (!used[e]) {
      used[e] = true;
      loop.push_back(welded[boundary[e].first]);
      // Next unused edge leaving this edge's end; at a pinch vertex any one closes a loop.
      const auto& next = outgoing[boundary[e].second];
      const auto it = std::find_if(next.begin(), next.end(), [&](size_t n) { return !used[n]; });
      if (it == next.end()) break;
      e = *it;
    }
    if (loop.size() >= 3) loops.push_back(std::move(loop));
  }
  return loops;
}

// ---------------------------------------------------------------------------------------
// Minimal bounding rectangle.

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Andrew's monotone chain; counter-clockwise, no collinear points.
std::vector<Vec2> convexHull(std::vector<Vec2> pts) {
  std::sort(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Vec2> hull(2 * pts.size());
  size_t k = 0;
  for (const Vec2& p : pts) {
    while (k >= 2 && cross2(hull[k - 2], hull[k - 1], p) <= 0.0) --k;
    hull[k++] = p;
  }
  for (size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross2(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

struct Rectangle2 {
  Vec2 axis{1.0, 0.0};  // unit; the other axis is axis rotated +90°
  Vec2 lo{0.0}, hi{0.0};  // extents along (axis, perpendicular)
  double area() const { return (hi.x - lo.x) * (hi.y - lo.y); }
};

Rectangle2 rectangleAlong(const Vec2& axis, const std::vector<Vec2>& pts) {
  const Vec2 perp(-axis.y, axis.x);
  Rectangle2 r{axis, Vec2(std::numeric_limits<double>::infinity()), Vec2(-std::numeric_limits<double>::infinity())};
  for (const Vec2& p : pts) {
    const Vec2 q(glm::dot(p, axis), glm::dot(p, perp));
    r.lo = glm::min(r.lo, q);
    r.hi = glm::max(r.hi, q);
  }
  return r;
}

// The minimum-area rectangle has a side on a hull edge (Freeman & Shapira 1975): try each
// edge direction. Quadratic in the hull size, which stays small for building polygons.
Rectangle2 minimumAreaRectangle(const std::vector<Vec2>& pts) {
  const std::vector<Vec2> hull = convexHull(pts);
  Rectangle2 best = rectangleAlong(Vec2(1.0, 0.0), hull.empty() ? pts : hull);
  for (size_t i = 0; i < hull.size(); ++i) {
    const Vec2 edge = hull[(i + 1) % hull.size()] - hull[i];
    const double len = glm::length(edge);
    if (!(len > 0.0)) continue;
    const Rectangle2 r = rectangleAlong(edge / len, hull);
    if (r.area() < best.area()) best = r;
  }
  return best;
}

// Two unit vectors completing n to a right-handed basis (e1 × e2 = n).
std::pair<Vec3, Vec3> planeBasis(const Vec3& n) {
  const Vec3 helper = std::abs(n.x) < 0.9 ? Vec3(1.0, 0.0, 0.0) : Vec3(0.0, 1.0, 0.0);
  const Vec3 e1 = glm::normalize(glm::cross(helper, n));
  return {e1, glm::cross(n, e1)};
}

Frame boundingFrame(const Scene& scene, const std::vector<uint32_t>& members, const Vec3& normal, const Vec3& anchor) {
  const auto [e1, e2] = planeBasis(normal);
  // Coordinates relative to a point of the polygon: no cancellation far from the origin.
  std::vector<Vec2> pts;
  pts.reserve(members.size() * 3);
  for (const uint32_t t : members)
    for (const Vec3& p : scene.triangles[t].p) pts.emplace_back(glm::dot(p - anchor, e1), glm::dot(p - anchor, e2));
  Rectangle2 r = minimumAreaRectangle(pts);
  // A relative margin so that rounding in Frame::local keeps every vertex inside [0, 1]².
  const double margin = 1e-9 * std::max(r.hi.x - r.lo.x, r.hi.y - r.lo.y);
  r.lo -= Vec2(margin);
  r.hi += Vec2(margin);
  const Vec3 a = r.axis.x * e1 + r.axis.y * e2;
  const Vec3 b = glm::cross(normal, a);  // axis rotated +90° in the plane: a × b = normal
  Frame f;
  f.origin = anchor + r.lo.x * a + r.lo.y * b;  // the anchor lies on the polygon's plane
  f.u = (r.hi.x - r.lo.x) * a;
  f.v = (r.hi.y - r.lo.y) * b;
  return f;
}

Polygon buildPolygon(const Scene& scene, std::vector<uint32_t> members, const std::vector<Corners>& corners,
                     const std::vector<Vec3>& welded) {
  Polygon poly;
  poly.material = scene.triangles[members.front()].material;
  poly.region = scene.triangles[members.front()].region;
  // Area-weighted mean normal and centroid: the best plane through all members.
  Vec3 weighted(0.0), centroid(0.0);
  for (const uint32_t t : members) {
    const Triangle& tri = scene.triangles[t];
    const Vec3 c = glm::cross(tri.p[1] - tri.p[0], tri.p[2] - tri.p[0]);
    weighted += c;
    centroid += 0.5 * glm::length(c) * (tri.p[0] + tri.p[1] + tri.p[2]) / 3.0;
    poly.area += tri.area();
  }
  poly.normal = glm::normalize(weighted);
  centroid /= poly.area;
  poly.plane_d = glm::dot(poly.normal, centroid);
  poly.frame = boundingFrame(scene, members, poly.normal, centroid);
  for (const uint32_t t : members) {
    const Triangle& tri = scene.triangles[t];
    poly.local_tris.push_back({poly.frame.local(tri.p[0]), poly.frame.local(tri.p[1]), poly.frame.local(tri.p[2])});
  }
  poly.loops = boundaryLoops(members, corners, welded);
  poly.triangles = std::move(members);
  return poly;
}

// ---------------------------------------------------------------------------------------
// Coplanar overlaps.

// The polygon's triangles as convex parts of its frame (what it covers before any overlap).
std::vector<Polygon2> triangleParts(const Polygon& p) {
  std::vector<Polygon2> parts;
  parts.reserve(p.local_tris.size());
  for (const auto& t : p.local_tris) parts.push_back({t[0], t[1], t[2]});
  return parts;
}

// `part` of polygon `from`'s frame in the frame `to` (the same plane, within the tolerance).
Polygon2 reframed(const Polygon2& part, const Frame& from, const Frame& to) {
  Polygon2 out;
  out.reserve(part.size());
  for (const Vec2& st : part) out.push_back(to.local(from.point(st.x, st.y)));
  return out;
}

struct Box2 {
  Vec2 lo{std::numeric_limits<double>::infinity()}, hi{-std::numeric_limits<double>::infinity()};
  void add(const Vec2& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  bool overlaps(const Box2& o, double margin) const {
    return lo.x < o.hi.x - margin && o.lo.x < hi.x - margin && lo.y < o.hi.y - margin && o.lo.y < hi.y - margin;
  }
};

Box2 boundsOf(const Polygon2& part) {
  Box2 b;
  for (const Vec2& p : part) b.add(p);
  return b;
}

// Polygons keyed by their plane: the normal rounded to 1e-3 and the offset in cells four
// tolerances wide, so that two coplanar ones share a key or have neighbouring offsets.
struct PlaneKey {
  int64_t nx, ny, nz, d;
  bool operator==(const PlaneKey&) const = default;
};
struct PlaneKeyHash {
  size_t operator()(const PlaneKey& k) const {
    const auto d = static_cast<uint64_t>(k.d) * 0x9E3779B97F4A7C15ull;
    return CellHash{}({k.nx, k.ny, k.nz}) ^ static_cast<size_t>(d ^ (d >> 29));
  }
};
PlaneKey planeKey(const Polygon& p, double cell) {
  const auto r = [](double x) { return static_cast<int64_t>(std::llround(x * 1e3)); };
  const double d = std::clamp(std::floor(p.plane_d / cell), -4e18, 4e18);
  return {r(p.normal.x), r(p.normal.y), r(p.normal.z), static_cast<int64_t>(d)};
}

// The world area where two polygons overlap (0 unless they are coplanar, facing the same way).
double coplanarOverlap(const Polygon& a, const Polygon& b, double distance, double angle_tolerance) {
  if (1.0 - glm::dot(a.normal, b.normal) > angle_tolerance || std::abs(a.plane_d - b.plane_d) > distance) return 0.0;
  double area = 0.0;
  const std::vector<Polygon2> parts_a = triangleParts(a);
  for (const Polygon2& part_b : triangleParts(b)) {
    const Polygon2 q = reframed(part_b, b.frame, a.frame);
    const Box2 qb = boundsOf(q);
    for (const Polygon2& part_a : parts_a)
      if (boundsOf(part_a).overlaps(qb, 0.0)) area += overlapArea(part_a, q);
  }
  return area * a.frame.area();
}

double perimeter(const Polygon& p) {
  double length = 0.0;
  for (const auto& loop : p.loops)
    for (size_t i = 0; i < loop.size(); ++i) length += glm::length(loop[(i + 1) % loop.size()] - loop[i]);
  return length;
}

// Of two overlapping polygons, the one that keeps the overlap: the smaller, or the earlier.
bool keepsOverlap(const std::vector<Polygon>& polygons, uint32_t i, uint32_t j) {
  const double ai = polygons[i].area, aj = polygons[j].area;
  if (std::abs(ai - aj) > 1e-9 * std::max(ai, aj)) return ai < aj;
  return i < j;
}

// For each polygon, the smaller polygons lying over it; `group` are polygons of one plane key
// and its neighbour, swept along one axis of their plane.
void findOverlaps(const std::vector<Polygon>& polygons, const std::vector<uint32_t>& group, double distance,
                  double angle_tolerance, std::vector<std::vector<uint32_t>>& over) {
  const auto [e1, e2] = planeBasis(polygons[group.front()].normal);
  std::vector<std::pair<Box2, uint32_t>> boxes;
  boxes.reserve(group.size());
  for (const uint32_t i : group) {
    Box2 b;
    for (const auto& t : polygons[i].local_tris)
      for (const Vec2& st : t) {
        const Vec3 x = polygons[i].frame.point(st.x, st.y);
        b.add({glm::dot(x, e1), glm::dot(x, e2)});
      }
    boxes.emplace_back(b, i);
  }
  std::sort(boxes.begin(), boxes.end(), [](const auto& a, const auto& b) {
    return a.first.lo.x < b.first.lo.x || (a.first.lo.x == b.first.lo.x && a.second < b.second);
  });
  for (size_t a = 0; a < boxes.size(); ++a)
    for (size_t b = a + 1; b < boxes.size() && boxes[b].first.lo.x < boxes[a].first.hi.x - distance; ++b) {
      if (!boxes[a].first.overlaps(boxes[b].first, distance)) continue;
      const uint32_t i = boxes[a].second, j = boxes[b].second;
      const double overlap = coplanarOverlap(polygons[i], polygons[j], distance, angle_tolerance);
      // Neighbours whose shared edge rounding moved within the tolerance overlap in a strip
      // no wider than it: not one surface over another.
      const double strip = distance * std::min(perimeter(polygons[i]), perimeter(polygons[j]));
      if (!(overlap > strip) || !(overlap > 1e-9 * std::min(polygons[i].area, polygons[j].area))) continue;
      if (keepsOverlap(polygons, i, j)) over[j].push_back(i);
      else over[i].push_back(j);
    }
}

// `p`'s triangles less the polygons in `over` (their triangles, not what they keep: a point
// goes to the smallest polygon over it, whichever polygons lie between).
std::vector<Polygon2> partsLeft(const Polygon& p, const std::vector<Polygon>& polygons, const std::vector<uint32_t>& over) {
  constexpr double kSliver = 1e-12;  // frame coordinates: the frame is the unit square
  std::vector<Polygon2> parts = triangleParts(p);
  for (const uint32_t j : over)
    for (const Polygon2& hider : triangleParts(polygons[j])) {
      const Polygon2 q = reframed(hider, polygons[j].frame, p.frame);
      const Box2 qb = boundsOf(q);
      std::vector<Polygon2> next;
      for (Polygon2& part : parts) {
        if (!boundsOf(part).overlaps(qb, 0.0) || overlapArea(part, q) <= kSliver) {
          next.push_back(std::move(part));
          continue;
        }
        for (Polygon2& piece : subtractConvex(part, q, kSliver)) next.push_back(std::move(piece));
      }
      parts = std::move(next);
    }
  return parts;
}

}  // namespace

OverlapStats hideCoplanarOverlaps(std::vector<Polygon>& polygons, double distance, double angle_tolerance) {
  const double cell = std::max(4.0 * distance, 1e-300);
  std::unordered_map<PlaneKey, std::vector<uint32_t>, PlaneKeyHash> planes;
  for (uint32_t i = 0; i < polygons.size(); ++i) planes[planeKey(polygons[i], cell)].push_back(i);
  std::vector<std::vector<uint32_t>> over(polygons.size());
  for (const auto& [key, members] : planes) {
    std::vector<uint32_t> group = members;
    if (const auto next = planes.find({key.nx, key.ny, key.nz, key.d + 1}); next != planes.end())
      group.insert(group.end(), next->second.begin(), next->second.end());
    findOverlaps(polygons, group, distance, angle_tolerance, over);
  }
  // The map's order is not the input's: sorted, the result depends on the polygons alone.
  for (auto& o : over) {
    std::sort(o.begin(), o.end());
    o.erase(std::unique(o.begin(), o.end()), o.end());
  }

  OverlapStats stats;
  std::vector<bool> removed(polygons.size(), false);
  std::vector<std::vector<Polygon2>> left(polygons.size());
  for (uint32_t i = 0; i < polygons.size(); ++i) {
    if (over[i].empty()) continue;
    left[i] = partsLeft(polygons[i], polygons, over[i]);
    double area = 0.0;
    for (const Polygon2& part : left[i]) area += std::abs(signedArea(part));
    area *= polygons[i].frame.area();
    removed[i] = !(area > 1e-9 * polygons[i].area);
    ++(removed[i] ? stats.removed : stats.trimmed);
    if (!removed[i]) polygons[i].area = area;
  }
  if (stats.trimmed + stats.removed == 0) return stats;

  // A removed polygon hands on the polygons over it (smaller or earlier: no cycle).
  const std::function<void(uint32_t, std::vector<uint32_t>&)> visibleOver = [&](uint32_t j, std::vector<uint32_t>& out) {
    if (!removed[j]) out.push_back(j);
    else
      for (const uint32_t k : over[j]) visibleOver(k, out);
  };
  std::vector<uint32_t> renumbered(polygons.size(), 0);
  uint32_t next = 0;
  for (uint32_t i = 0; i < polygons.size(); ++i) renumbered[i] = removed[i] ? 0 : next++;
  std::vector<Polygon> kept;
  kept.reserve(next);
  for (uint32_t i = 0; i < polygons.size(); ++i) {
    if (removed[i]) continue;
    Polygon& p = polygons[i];
    if (!over[i].empty()) {
      p.visible_parts = std::move(left[i]);
      std::vector<uint32_t> hiders;
      for (const uint32_t j : over[i]) visibleOver(j, hiders);
      std::sort(hiders.begin(), hiders.end());
      hiders.erase(std::unique(hiders.begin(), hiders.end()), hiders.end());
      for (const uint32_t j : hiders) p.hidden_by.push_back(renumbered[j]);
    }
    kept.push_back(std::move(p));
  }
  polygons = std::move(kept);
  return stats;
}

std::vector<Polygon> mergeCoplanarTriangles(const Scene& scene, const MergeOptions& options, OverlapStats* overlaps) {
  const double distance = options.distance_tolerance * scene.diagonal();
  VertexWelder welder(distance);
  std::vector<Corners> corners(scene.triangles.size());
  for (size_t t = 0; t < scene.triangles.size(); ++t)
    for (size_t k = 0; k < 3; ++k) corners[t][k] = welder.weld(scene.triangles[t].p[k]);
  const std::vector<Edge> edges = sortedEdges(corners);

  // Seeds in increasing index order: each polygon's seed is its smallest triangle, so the
  // output is already sorted by it.
  PolygonGrower grower(scene, corners, edges, options, distance);
  std::vector<Polygon> polygons;
  for (uint32_t seed = 0; seed < scene.triangles.size(); ++seed) {
    if (grower.assigned(seed)) continue;  // merged already, or of no area
    polygons.push_back(buildPolygon(scene, options.merge ? grower.grow(seed) : std::vector<uint32_t>{seed}, corners,
                                    welder.positions()));
  }
  const OverlapStats stats = hideCoplanarOverlaps(polygons, distance, options.angle_tolerance);
  if (overlaps) *overlaps = stats;
  return polygons;
}

}  // namespace rad
