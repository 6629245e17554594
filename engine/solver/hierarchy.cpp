#include "engine/solver/hierarchy.h"

#include <algorithm>
#include <cmath>

namespace rad {
namespace {

constexpr double kFullCoverage = 1.0 - 1e-9;

Polygon2 rectangle(double s0, double t0, double s1, double t1) {
  return {{s0, t0}, {s1, t0}, {s1, t1}, {s0, t1}};
}

}  // namespace

std::vector<FrameRect> childRects(const FrameRect& e, const Frame& frame) {
  const double w = (e.s1 - e.s0) * glm::length(frame.u);
  const double h = (e.t1 - e.t0) * glm::length(frame.v);
  const double sm = 0.5 * (e.s0 + e.s1);
  const double tm = 0.5 * (e.t0 + e.t1);
  // A thin element is cut across its length into two strips rather than into four
  // ever thinner quads.
  if (w > 2.0 * h) return {{e.s0, e.t0, sm, e.t1}, {sm, e.t0, e.s1, e.t1}};
  if (h > 2.0 * w) return {{e.s0, e.t0, e.s1, tm}, {e.s0, tm, e.s1, e.t1}};
  return {{e.s0, e.t0, sm, tm}, {sm, e.t0, e.s1, tm}, {e.s0, tm, sm, e.t1}, {sm, tm, e.s1, e.t1}};
}

namespace {

double childWeight(const Element& c) { return (c.s1 - c.s0) * (c.t1 - c.t0) * c.coverage; }

void pullFromChildren(SurfaceHierarchy& h, int32_t index) {
  Element& e = h.elements[index];
  double total = 0.0;
  Rgb irradiance(0.0), radiosity(0.0), unshot(0.0);
  for (int32_t c = 0; c < e.child_count; ++c) {
    const Element& child = h.elements[e.first_child + c];
    const double w = childWeight(child);
    total += w;
    irradiance += w * child.irradiance;
    radiosity += w * child.radiosity;
    unshot += w * child.unshot;
  }
  if (total <= 0.0) return;  // no child inside the polygon: keep the pushed-down values
  e.irradiance = irradiance / total;
  e.radiosity = radiosity / total;
  e.unshot = unshot / total;
}

void pushPullAt(SurfaceHierarchy& h, int32_t index, const Rgb& inherited, const Rgb& rho) {
  const Rgb total = inherited + h.elements[index].gathered;
  h.elements[index].gathered = Rgb(0.0);
  if (h.elements[index].isLeaf()) {
    Element& e = h.elements[index];
    e.irradiance += total;
    e.radiosity += rho * total;
    e.unshot += rho * total;
    return;
  }
  const int32_t first = h.elements[index].first_child;
  const int32_t count = h.elements[index].child_count;
  for (int32_t c = 0; c < count; ++c) pushPullAt(h, first + c, total, rho);
  pullFromChildren(h, index);
}

}  // namespace

Pieces polygonPieces(const Polygon& polygon) {
  Pieces pieces;
  pieces.reserve(polygon.local_tris.size());
  for (const auto& tri : polygon.local_tris) pieces.push_back({tri[0], tri[1], tri[2]});
  return pieces;
}

double piecesArea(const Pieces& pieces) {
  double a = 0.0;
  for (const auto& p : pieces) a += std::abs(signedArea(p));
  return a;
}

Pieces clipPieces(const Pieces& pieces, double s0, double t0, double s1, double t1) {
  Pieces out;
  for (const auto& p : pieces) {
    Polygon2 clipped = clipToRect(p, s0, t0, s1, t1);
    if (!clipped.empty() && std::abs(signedArea(clipped)) > 0.0) out.push_back(std::move(clipped));
  }
  const double rect_area = (s1 - s0) * (t1 - t0);
  // A fully covered rectangle is one piece: cheaper and exact.
  if (!out.empty() && piecesArea(out) >= kFullCoverage * rect_area) return {rectangle(s0, t0, s1, t1)};
  return out;
}

std::vector<Vec3> toWorld(const Frame& frame, const Polygon2& piece) {
  std::vector<Vec3> world;
  world.reserve(piece.size());
  for (const auto& p : piece) world.push_back(frame.point(p.x, p.y));
  return world;
}

SurfaceHierarchy makeHierarchy(const Polygon& polygon) {
  SurfaceHierarchy h;
  Element root;
  root.coverage = std::clamp(polygon.area / std::max(polygon.frame.area(), 1e-300), 0.0, 1.0);
  h.elements.push_back(root);
  return h;
}

std::vector<Pieces> splitElement(SurfaceHierarchy& h, int32_t index, const Frame& frame,
                                 const Pieces& pieces) {
  const std::vector<FrameRect> rects = childRects(rectOf(h.elements[index]), frame);
  const int32_t first = static_cast<int32_t>(h.elements.size());
  std::vector<Pieces> child_pieces;
  child_pieces.reserve(rects.size());
  for (const FrameRect& r : rects) {
    Element child = h.elements[index];
    child.s0 = r.s0;
    child.t0 = r.t0;
    child.s1 = r.s1;
    child.t1 = r.t1;
    child.first_child = -1;
    child.child_count = 0;
    child.gathered = Rgb(0.0);
    Pieces p = clipPieces(pieces, r.s0, r.t0, r.s1, r.t1);
    child.coverage = std::clamp(piecesArea(p) / ((r.s1 - r.s0) * (r.t1 - r.t0)), 0.0, 1.0);
    child_pieces.push_back(std::move(p));
    h.elements.push_back(child);
  }
  h.elements[index].first_child = first;
  h.elements[index].child_count = static_cast<int32_t>(rects.size());
  return child_pieces;
}

std::vector<Pieces> childPieces(const SurfaceHierarchy& h, int32_t index, const Pieces& pieces) {
  const Element& e = h.elements[index];
  std::vector<Pieces> out;
  out.reserve(e.child_count);
  for (int32_t c = 0; c < e.child_count; ++c) {
    const Element& child = h.elements[e.first_child + c];
    out.push_back(clipPieces(pieces, child.s0, child.t0, child.s1, child.t1));
  }
  return out;
}

void pushPull(SurfaceHierarchy& h, const Rgb& reflectance) {
  pushPullAt(h, 0, Rgb(0.0), reflectance);
}

Rgb unshotFlux(const SurfaceHierarchy& h, const Frame& frame) {
  const Element& root = h.elements[0];
  return root.unshot * (root.coverage * frame.area());
}

void clearUnshot(SurfaceHierarchy& h) {
  for (auto& e : h.elements) e.unshot = Rgb(0.0);
}

const Element& SurfaceHierarchy::leafAt(double s, double t) const {
  s = std::clamp(s, 0.0, 1.0);
  t = std::clamp(t, 0.0, 1.0);
  int32_t index = 0;
  while (!elements[index].isLeaf()) {
    const Element& e = elements[index];
    int32_t next = e.first_child;
    for (int32_t c = 0; c < e.child_count; ++c)
      if (elements[e.first_child + c].contains(s, t)) {
        next = e.first_child + c;
        break;
      }
    index = next;
  }
  return elements[index];
}

size_t SurfaceHierarchy::leafCount() const {
  return static_cast<size_t>(
      std::count_if(elements.begin(), elements.end(), [](const Element& e) { return e.isLeaf(); }));
}

}  // namespace rad
