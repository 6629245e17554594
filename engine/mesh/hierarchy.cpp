#include "engine/mesh/hierarchy.h"

#include "engine/kernel/gauss_legendre.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace rad {
namespace {

constexpr double kFullCoverage = 1.0 - 1e-9;

Polygon2 rectangle(double s0, double t0, double s1, double t1) {
  return {{s0, t0}, {s1, t0}, {s1, t1}, {s0, t1}};
}

}  // namespace

std::vector<FrameRect> childRects(const FrameRect& e, const Frame& frame, double strip_aspect) {
  const double w = (e.s1 - e.s0) * glm::length(frame.u);
  const double h = (e.t1 - e.t0) * glm::length(frame.v);
  const double sm = 0.5 * (e.s0 + e.s1);
  const double tm = 0.5 * (e.t0 + e.t1);
  // A thin element is cut across its length into four strips rather than into four ever
  // thinner quads: the function varies least across the short side.
  const bool strips = strip_aspect > 0.0 && std::isfinite(strip_aspect);
  if (strips && w > strip_aspect * h) {
    std::vector<FrameRect> out;
    for (int k = 0; k < 4; ++k)
      out.push_back({e.s0 + 0.25 * k * (e.s1 - e.s0), e.t0, k == 3 ? e.s1 : e.s0 + 0.25 * (k + 1) * (e.s1 - e.s0), e.t1});
    return out;
  }
  if (strips && h > strip_aspect * w) {
    std::vector<FrameRect> out;
    for (int k = 0; k < 4; ++k)
      out.push_back({e.s0, e.t0 + 0.25 * k * (e.t1 - e.t0), e.s1, k == 3 ? e.t1 : e.t0 + 0.25 * (k + 1) * (e.t1 - e.t0)});
    return out;
  }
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

void pushPullAt(SurfaceHierarchy& h, int32_t index, const Rgb& inherited, const Rgb& rho, const Rgb& rho_unshot) {
  const Rgb total = inherited + h.elements[index].gathered;
  h.elements[index].gathered = Rgb(0.0);
  if (h.elements[index].isLeaf()) {
    Element& e = h.elements[index];
    e.irradiance += total;
    e.radiosity += rho * total;
    e.unshot += rho_unshot * total;
    return;
  }
  const int32_t first = h.elements[index].first_child;
  const int32_t count = h.elements[index].child_count;
  for (int32_t c = 0; c < count; ++c) pushPullAt(h, first + c, total, rho, rho_unshot);
  pullFromChildren(h, index);
}

constexpr Field kSolvedFields[] = {Field::irradiance, Field::radiosity, Field::unshot};

Coeffs scaled(const Rgb& rho, const Coeffs& c) {
  Coeffs out = c;
  for (Rgb& v : out) v *= rho;
  return out;
}

Coeffs sum(const Coeffs& a, const Coeffs& b) {
  Coeffs out = a;
  for (size_t k = 0; k < out.size(); ++k) out[k] += b[k];
  return out;
}

Coeffs zeroCoeffs() {
  Coeffs c{};
  c.fill(Rgb(0.0));
  return c;
}

// The polynomial path of pushPull: the gathered function of each level is pushed onto the
// children's bases, and each parent becomes the projection of its children.
void pushPullPolynomial(SurfaceHierarchy& h, int32_t index, const Coeffs& inherited, const Rgb& rho,
                        const Rgb& rho_unshot) {
  const Coeffs total = sum(inherited, h.coeffs(index, Field::gathered));
  h.setCoeffs(index, Field::gathered, zeroCoeffs());
  if (h.elements[index].isLeaf()) {
    h.addCoeffs(index, Field::irradiance, total);
    h.addCoeffs(index, Field::radiosity, scaled(rho, total));
    h.addCoeffs(index, Field::unshot, scaled(rho_unshot, total));
    return;
  }
  const int32_t first = h.elements[index].first_child;
  const int32_t count = h.elements[index].child_count;
  const FrameRect parent = rectOf(h.elements[index]);
  std::array<Coeffs, std::size(kSolvedFields)> pulled;
  pulled.fill(zeroCoeffs());
  for (int32_t c = 0; c < count; ++c) {
    const Transfer transfer(h.basis, parent, rectOf(h.elements[first + c]));
    pushPullPolynomial(h, first + c, transfer.push(total), rho, rho_unshot);
    for (size_t f = 0; f < std::size(kSolvedFields); ++f)
      transfer.pullAdd(h.coeffs(first + c, kSolvedFields[f]), pulled[f]);
  }
  for (size_t f = 0; f < std::size(kSolvedFields); ++f) h.setCoeffs(index, kSolvedFields[f], pulled[f]);
}

// ∫ over one triangle (frame coordinates) of φ_k of the rectangle, by the collapsed-square
// (Duffy) Gauss rule: exact for the biquadratic basis (degree 4) with 4 points per axis.
void addTriangleMoments(BasisKind kind, const FrameRect& r, const Vec2& a, const Vec2& b, const Vec2& c,
                        BasisValues& out) {
  const GaussRule g = gaussLegendre(4);
  const Vec2 ab = b - a, bc = c - b;
  const double det = std::abs(ab.x * bc.y - ab.y * bc.x);
  for (size_t i = 0; i < g.nodes.size(); ++i)
    for (size_t j = 0; j < g.nodes.size(); ++j) {
      const double u = g.nodes[i], v = g.nodes[j];
      const Vec2 x = a + u * ab + u * v * bc;
      const double w = g.weights[i] * g.weights[j] * det * u;
      const BasisValues phi = basisValues(kind, localU(r, x.x), localV(r, x.y));
      for (int k = 0; k < basisSize(kind); ++k) out[k] += w * phi[k];
    }
}

constexpr std::array<char, 4> kRecordMagic = {'H', 'I', 'E', '2'};

}  // namespace

BasisValues coveredMoments(BasisKind kind, const FrameRect& rect, const Pieces& pieces) {
  BasisValues m{};
  for (const Polygon2& p : pieces)
    for (size_t k = 1; k + 1 < p.size(); ++k) addTriangleMoments(kind, rect, p[0], p[k], p[k + 1], m);
  const double area = (rect.s1 - rect.s0) * (rect.t1 - rect.t0);
  for (double& v : m) v /= area;
  return m;
}

Coeffs SurfaceHierarchy::coeffs(int32_t element, Field f) const {
  Coeffs c = zeroCoeffs();
  c[0] = fieldOf(elements[element], f);
  const int n = functions();
  if (n == 1) return c;
  const size_t base = (static_cast<size_t>(element) * kFieldCount + static_cast<size_t>(f)) * (n - 1);
  for (int k = 1; k < n; ++k) c[k] = higher[base + k - 1];
  return c;
}

void SurfaceHierarchy::setCoeffs(int32_t element, Field f, const Coeffs& c) {
  fieldOf(elements[element], f) = c[0];
  const int n = functions();
  if (n == 1) return;
  const size_t base = (static_cast<size_t>(element) * kFieldCount + static_cast<size_t>(f)) * (n - 1);
  for (int k = 1; k < n; ++k) higher[base + k - 1] = c[k];
}

void SurfaceHierarchy::addCoeffs(int32_t element, Field f, const Coeffs& c) {
  fieldOf(elements[element], f) += c[0];
  const int n = functions();
  if (n == 1) return;
  const size_t base = (static_cast<size_t>(element) * kFieldCount + static_cast<size_t>(f)) * (n - 1);
  for (int k = 1; k < n; ++k) higher[base + k - 1] += c[k];
}

BasisValues SurfaceHierarchy::momentsOf(int32_t element) const {
  BasisValues m{};
  const int n = functions();
  if (n == 1) {
    m[0] = elements[element].coverage;
    return m;
  }
  for (int k = 0; k < n; ++k) m[k] = moments[static_cast<size_t>(element) * n + k];
  return m;
}

void SurfaceHierarchy::appendSide(const BasisValues& element_moments) {
  const int n = functions();
  if (n == 1) return;
  higher.resize(higher.size() + static_cast<size_t>(kFieldCount) * (n - 1), Rgb(0.0));
  for (int k = 0; k < n; ++k) moments.push_back(element_moments[k]);
}

Pieces polygonPieces(const Polygon& polygon) {
  if (!polygon.visible_parts.empty()) return polygon.visible_parts;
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

bool coversRect(const Pieces& pieces, const FrameRect& r) {
  return pieces.size() == 1 && pieces[0].size() == 4 &&
         std::abs(signedArea(pieces[0])) >= kFullCoverage * (r.s1 - r.s0) * (r.t1 - r.t0);
}

bool insidePieces(const Pieces& pieces, const Vec2& st) {
  for (const auto& p : pieces) {
    const double orientation = signedArea(p) >= 0.0 ? 1.0 : -1.0;
    bool inside = p.size() >= 3;
    for (size_t i = 0; i < p.size() && inside; ++i) {
      const Vec2 a = p[i], b = p[(i + 1) % p.size()];
      const Vec2 edge = b - a, to = st - a;
      const double scale = glm::length(edge) * glm::length(to);
      inside = orientation * (edge.x * to.y - edge.y * to.x) >= -1e-12 * scale;
    }
    if (inside) return true;
  }
  return false;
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

SurfaceHierarchy makeHierarchy(const Polygon& polygon, BasisKind basis) {
  SurfaceHierarchy h;
  h.basis = basis;
  Element root;
  root.coverage = std::clamp(polygon.area / std::max(polygon.frame.area(), 1e-300), 0.0, 1.0);
  h.elements.push_back(root);
  if (basis != BasisKind::haar) {
    BasisValues m = coveredMoments(basis, rectOf(root), polygonPieces(polygon));
    m[0] = root.coverage;  // the polygon's own area rather than its triangles' quadrature
    h.appendSide(m);
  }
  return h;
}

std::vector<Pieces> splitElement(SurfaceHierarchy& h, int32_t index, const Frame& frame,
                                 const Pieces& pieces, double strip_aspect) {
  const std::vector<FrameRect> rects = childRects(rectOf(h.elements[index]), frame, strip_aspect);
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
    const BasisValues m = h.basis == BasisKind::haar ? BasisValues{} : coveredMoments(h.basis, r, p);
    child_pieces.push_back(std::move(p));
    h.elements.push_back(child);
    h.appendSide(m);
  }
  h.elements[index].first_child = first;
  h.elements[index].child_count = static_cast<int32_t>(rects.size());
  if (h.basis != BasisKind::haar) {
    const FrameRect parent = rectOf(h.elements[index]);
    for (int32_t c = 0; c < static_cast<int32_t>(rects.size()); ++c) {
      const Transfer transfer(h.basis, parent, rects[static_cast<size_t>(c)]);
      for (Field f : kSolvedFields) h.setCoeffs(first + c, f, transfer.push(h.coeffs(index, f)));
    }
  }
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

void pushPull(SurfaceHierarchy& h, const Rgb& reflectance, const Rgb& unshot_reflectance) {
  if (h.basis == BasisKind::haar) return pushPullAt(h, 0, Rgb(0.0), reflectance, unshot_reflectance);
  pushPullPolynomial(h, 0, zeroCoeffs(), reflectance, unshot_reflectance);
}

namespace {

// ∫ over the polygon part of element e of a field, from its coefficients and moments.
Rgb fluxOnPolygon(const SurfaceHierarchy& h, const Frame& frame, int32_t e, Field f) {
  const Coeffs c = h.coeffs(e, f);
  const BasisValues m = h.momentsOf(e);
  Rgb sum(0.0);
  for (int k = 0; k < h.functions(); ++k) sum += m[k] * c[k];
  return sum * elementArea(frame, h.elements[e]);
}

}  // namespace

Rgb fieldFlux(const SurfaceHierarchy& h, const Frame& frame, Field f) {
  if (h.basis == BasisKind::haar) {
    const Element& root = h.elements[0];
    return fieldOf(root, f) * (root.coverage * frame.area());
  }
  // The projection onto the root is not exact on the polygon: the leaves hold the function.
  Rgb flux(0.0);
  for (int32_t e = 0; e < static_cast<int32_t>(h.elements.size()); ++e)
    if (h.elements[e].isLeaf()) flux += fluxOnPolygon(h, frame, e, f);
  return flux;
}

void addIrradianceShare(SurfaceHierarchy& h, const Rgb& share, const Rgb& reflectance) {
  const int n = h.functions();
  for (int32_t e = 0; e < static_cast<int32_t>(h.elements.size()); ++e) {
    if (n == 1) {
      Element& el = h.elements[e];
      const Rgb added = share * el.irradiance;
      el.irradiance += added;
      el.radiosity += reflectance * added;
      continue;
    }
    Coeffs irradiance = h.coeffs(e, Field::irradiance), radiosity = h.coeffs(e, Field::radiosity);
    for (int k = 0; k < n; ++k) {
      const Rgb added = share * irradiance[k];
      irradiance[k] += added;
      radiosity[k] += reflectance * added;
    }
    h.setCoeffs(e, Field::irradiance, irradiance);
    h.setCoeffs(e, Field::radiosity, radiosity);
  }
}

std::vector<Rgb> subtreeUnshotFlux(const SurfaceHierarchy& h, const Frame& frame) {
  std::vector<Rgb> flux(h.elements.size(), Rgb(0.0));
  // Children come after their parent: from the back, every child is summed before its parent.
  for (int32_t e = static_cast<int32_t>(h.elements.size()) - 1; e >= 0; --e) {
    const Element& el = h.elements[e];
    if (el.isLeaf()) {
      flux[e] = fluxOnPolygon(h, frame, e, Field::unshot);
      continue;
    }
    for (int32_t c = 0; c < el.child_count; ++c) flux[e] += flux[el.first_child + c];
  }
  return flux;
}

double gatheredFlux(const SurfaceHierarchy& h, const Frame& f) {
  double flux = 0.0;
  if (h.basis == BasisKind::haar) {
    for (const Element& e : h.elements) flux += luminance(e.gathered) * elementArea(f, e) * e.coverage;
    return flux;
  }
  for (int32_t e = 0; e < static_cast<int32_t>(h.elements.size()); ++e)
    flux += luminance(fluxOnPolygon(h, f, e, Field::gathered));
  return flux;
}

void clearUnshot(SurfaceHierarchy& h) {
  for (int32_t e = 0; e < static_cast<int32_t>(h.elements.size()); ++e) h.setCoeffs(e, Field::unshot, zeroCoeffs());
}

void scaleGathered(SurfaceHierarchy& h, const Rgb& scale) {
  for (Element& e : h.elements) e.gathered *= scale;
  if (h.basis == BasisKind::haar) return;
  const size_t n = static_cast<size_t>(h.functions()) - 1;
  for (size_t e = 0; e < h.elements.size(); ++e)
    for (size_t k = 0; k < n; ++k) h.higher[(e * kFieldCount + static_cast<size_t>(Field::gathered)) * n + k] *= scale;
}

void resetToEmission(SurfaceHierarchy& h, const Rgb& exitance) {
  Coeffs emitted = zeroCoeffs();
  emitted[0] = exitance;
  for (int32_t e = 0; e < static_cast<int32_t>(h.elements.size()); ++e) {
    h.setCoeffs(e, Field::irradiance, zeroCoeffs());
    h.setCoeffs(e, Field::radiosity, emitted);
    h.setCoeffs(e, Field::unshot, emitted);
    h.setCoeffs(e, Field::gathered, zeroCoeffs());
  }
}

namespace {

template <class T>
std::span<std::byte> bytesOf(std::vector<T>& v) {
  return std::as_writable_bytes(std::span<T>(v));
}

// Sizes `h` from a record's size and header and gives the buffers its bytes go to (the order
// of hierarchyRecordPieces); `header` takes the header's bytes.
std::vector<std::span<std::byte>> hierarchyLayout(SurfaceHierarchy& h, HierarchyRecordHeader& header, size_t size,
                                                  std::span<const std::byte> head, BasisKind expected,
                                                  const std::string& what) {
  const bool tagged = head.size() >= sizeof(header) && std::memcmp(head.data(), kRecordMagic.data(), 4) == 0;
  if (tagged) {
    std::memcpy(&header, head.data(), sizeof(header));
  } else {
    // A bare element array: the Haar record of builds before the bases.
    header = {kRecordMagic, static_cast<uint32_t>(BasisKind::haar), size / sizeof(Element), 0, 0};
    if (size % sizeof(Element) != 0) throw std::runtime_error(what + ": the hierarchy record has the wrong size");
  }
  if (header.basis > static_cast<uint32_t>(BasisKind::quadratic))
    throw std::runtime_error(what + ": unknown basis " + std::to_string(header.basis));
  h.basis = static_cast<BasisKind>(header.basis);
  if (h.basis != expected)
    throw std::runtime_error(what + ": stored in basis " + basisName(h.basis) + ", but the surface is solved in " +
                             basisName(expected));
  const size_t n = static_cast<size_t>(h.functions());
  const size_t body = size - (tagged ? sizeof(header) : 0);
  if (header.elements == 0 || header.higher != header.elements * kFieldCount * (n - 1) ||
      header.moments != (n == 1 ? 0 : header.elements * n) ||
      body != header.elements * sizeof(Element) + header.higher * sizeof(Rgb) + header.moments * sizeof(double))
    throw std::runtime_error(what + ": the hierarchy record has the wrong size");
  h.elements.resize(header.elements);
  h.higher.resize(header.higher);
  h.moments.resize(header.moments);
  std::vector<std::span<std::byte>> buffers;
  if (tagged) buffers.push_back(std::as_writable_bytes(std::span(&header, 1)));
  for (const auto b : {bytesOf(h.elements), bytesOf(h.higher), bytesOf(h.moments)})
    if (!b.empty()) buffers.push_back(b);
  return buffers;
}

}  // namespace

HierarchyRecordPieces::HierarchyRecordPieces(const SurfaceHierarchy& h)
    : header_{kRecordMagic, static_cast<uint32_t>(h.basis), h.elements.size(), h.higher.size(), h.moments.size()},
      pieces_{std::as_bytes(std::span(&header_, 1)), std::as_bytes(std::span(h.elements)),
              std::as_bytes(std::span(h.higher)), std::as_bytes(std::span(h.moments))} {}

std::vector<std::byte> hierarchyRecord(const SurfaceHierarchy& h) {
  const HierarchyRecordPieces pieces(h);
  std::vector<std::byte> bytes;
  for (const auto& piece : pieces.pieces()) bytes.insert(bytes.end(), piece.begin(), piece.end());
  return bytes;
}

SurfaceHierarchy readHierarchyRecord(std::span<const std::byte> bytes, BasisKind expected, const std::string& what) {
  SurfaceHierarchy h;
  HierarchyRecordHeader header{};
  storage::copyIntoLayout(
      bytes, [&](size_t size, std::span<const std::byte> head) { return hierarchyLayout(h, header, size, head, expected, what); },
      sizeof(HierarchyRecordHeader));
  return h;
}

std::optional<SurfaceHierarchy> getHierarchy(const storage::ElementStore& store, storage::RecordKey key,
                                             BasisKind expected, const std::string& what) {
  SurfaceHierarchy h;
  HierarchyRecordHeader header{};
  const bool found = store.getInto(key, sizeof(HierarchyRecordHeader), [&](size_t size, std::span<const std::byte> head) {
    return hierarchyLayout(h, header, size, head, expected, what);
  });
  if (!found) return std::nullopt;
  return h;
}

void putHierarchy(storage::ElementStore& store, storage::RecordKey key, const SurfaceHierarchy& h) {
  const HierarchyRecordPieces pieces(h);
  store.putPieces(key, pieces.pieces());
}

Rgb SurfaceHierarchy::valueAt(Field f, double s, double t) const {
  const int32_t leaf = leafIndexAt(s, t);
  if (basis == BasisKind::haar) return fieldOf(elements[leaf], f);
  const FrameRect r = rectOf(elements[leaf]);
  return evaluate(basis, coeffs(leaf, f), std::clamp(localU(r, s), 0.0, 1.0), std::clamp(localV(r, t), 0.0, 1.0));
}

int32_t SurfaceHierarchy::leafIndexAt(double s, double t) const {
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
  return index;
}

size_t SurfaceHierarchy::leafCount() const {
  return static_cast<size_t>(
      std::count_if(elements.begin(), elements.end(), [](const Element& e) { return e.isLeaf(); }));
}

}  // namespace rad
