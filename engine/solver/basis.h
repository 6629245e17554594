#pragma once
// Orthonormal tensor-product Legendre bases on an element's frame rectangle (issue 3, the seed's
// 5.6): M1 (Haar, one constant), M2 (bilinear, 4 functions), M3 (biquadratic, 9 functions).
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

int basisOrder(BasisKind kind);  // 1D functions per axis: 1, 2, 3
inline int basisSize(BasisKind kind) { return basisOrder(kind) * basisOrder(kind); }
std::string basisName(BasisKind kind);  // "haar", "linear", "quadratic"
// The basis a name means: haar, linear, quadratic, or the seed's m1, m2, m3; nullopt otherwise.
std::optional<BasisKind> basisFromName(std::string_view name);
// Gauss–Legendre points per axis for projecting onto the basis: at least `requested` and enough
// that the rule integrates a product of two basis functions exactly.
int basisQuadratureOrder(BasisKind kind, int requested);

// Legendre polynomial of the given degree (0..2) on [0, 1], normalised so ∫_0^1 P_i P_j = δ_ij.
double legendre01(int degree, double x);
BasisValues basisValues(BasisKind kind, double u, double v);
Rgb evaluate(BasisKind kind, const Coeffs& c, double u, double v);
double evaluate(BasisKind kind, const BasisValues& c, double u, double v);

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
