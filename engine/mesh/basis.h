#pragma once
// Orthonormal tensor-product Legendre bases on an element's frame rectangle (the seed's 5.6): M1 (Haar, one constant), M2 (bilinear, 4 functions), M3 (biquadratic, 9 functions).
//
// The functions live on the element's local coordinates (u, v) ∈ [0, 1]² and are orthonormal
// for the mean over the rectangle, (1/|R|)∫_R φ_a φ_b = δ_ab, with φ_0 = 1: coefficient 0 is the
// element's mean, which keeps the Haar fields of an element meaningful for every basis.
// Function (i, j) = P_i(u)·P_j(v) has index i·order + j.
#include "engine/core/types.h"
#include "engine/options.h"

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace rad {

// A rectangle in a polygon's frame coordinates (s, t).
struct FrameRect {
  double s0, t0, s1, t1;
};

constexpr int kMaxBasisOrder = 3;
constexpr int kMaxBasisFunctions = kMaxBasisOrder * kMaxBasisOrder;
using BasisValues = std::array<double, kMaxBasisFunctions>;  // unused entries are zero
using Coeffs = std::array<Rgb, kMaxBasisFunctions>;          // RGB coefficients, unused zero

// An element basis: the functions an element's radiosity is expanded in. Built by name from
// the job spec's `basis` component (Basis::named), or from the kind a hierarchy records.
class Basis {
 public:
  static const Basis& of(BasisKind kind);
  // haar, linear, quadratic, or the seed's m1, m2, m3; nullptr otherwise.
  static const Basis* named(std::string_view name);
  virtual ~Basis() = default;

  virtual BasisKind kind() const = 0;
  virtual std::string_view name() const = 0;  // "haar", "linear", "quadratic"
  virtual int order() const = 0;              // 1D functions per axis: 1, 2, 3
  int size() const { return order() * order(); }
  // Gauss–Legendre points per axis for projecting onto the basis: at least `requested` and
  // enough that the rule integrates a product of two basis functions exactly.
  virtual int quadratureOrder(int requested) const = 0;
  virtual BasisValues values(double u, double v) const = 0;
  virtual Rgb evaluate(const Coeffs& c, double u, double v) const = 0;
  virtual double evaluate(const BasisValues& c, double u, double v) const = 0;
};

// The same, for code that holds a hierarchy's recorded kind.
inline int basisOrder(BasisKind kind) { return Basis::of(kind).order(); }
inline int basisSize(BasisKind kind) { return Basis::of(kind).size(); }
inline std::string basisName(BasisKind kind) { return std::string(Basis::of(kind).name()); }
std::optional<BasisKind> basisFromName(std::string_view name);
inline int basisQuadratureOrder(BasisKind kind, int requested) { return Basis::of(kind).quadratureOrder(requested); }

// Legendre polynomial of the given degree (0..2) on [0, 1], normalised so ∫_0^1 P_i P_j = δ_ij.
double legendre01(int degree, double x);
inline BasisValues basisValues(BasisKind kind, double u, double v) { return Basis::of(kind).values(u, v); }
inline Rgb evaluate(BasisKind kind, const Coeffs& c, double u, double v) { return Basis::of(kind).evaluate(c, u, v); }
inline double evaluate(BasisKind kind, const BasisValues& c, double u, double v) {
  return Basis::of(kind).evaluate(c, u, v);
}

// Local coordinates of frame point (s, t) in the rectangle.
inline double localU(const FrameRect& r, double s) { return (s - r.s0) / (r.s1 - r.s0); }
inline double localV(const FrameRect& r, double t) { return (t - r.t0) / (r.t1 - r.t0); }

// Projection of samples taken at the order × order Gauss–Legendre points of the rectangle
// (index i·order + j: i along u, j along v) onto the basis.
BasisValues projectSamples(BasisKind kind, int order, std::span<const double> values);
Coeffs projectSamples(BasisKind kind, int order, std::span<const Rgb> values);

// The exchange of coefficients between a parent rectangle and any axis-aligned rectangle inside
// it (a quadrant, a strip), from the same Gauss quadrature: push gives the child's coefficients
// of the parent's polynomial (exact: it is a polynomial of the same degrees on the child), pull
// adds the child's share of the L2 projection of a piecewise function onto the parent.
class Transfer {
 public:
  Transfer(BasisKind kind, const FrameRect& parent, const FrameRect& child);
  Coeffs push(const Coeffs& parent) const;
  void pullAdd(const Coeffs& child, Coeffs& parent) const;

 private:
  int order_;
  double area_ratio_;  // |child| / |parent|
  // m[i·order + j] = ∫_0^1 P_i(a + (b − a)x) P_j(x) dx, with [a, b] the child's span.
  std::array<double, kMaxBasisFunctions> mu_{}, mv_{};
};

}  // namespace rad

namespace rad {
// L2 norm (over the rectangle, for the mean measure) of samples at the order × order Gauss
// points minus the polynomial `c` there: the error a projection leaves.
double projectionError(BasisKind kind, int order, std::span<const double> values, const BasisValues& c);
}  // namespace rad
