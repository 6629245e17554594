#include "engine/mesh/basis.h"

#include "engine/kernel/gauss_legendre.h"

#include <cmath>
#include <stdexcept>

namespace rad {
namespace {

// Exact for the product of two polynomials of degree ≤ 2.
constexpr int kTransferQuadrature = 3;

std::array<double, kMaxBasisFunctions> spanMatrix(int order, double a, double b) {
  std::array<double, kMaxBasisFunctions> m{};
  const GaussRule g = gaussLegendre(kTransferQuadrature);
  for (int i = 0; i < order; ++i)
    for (int j = 0; j < order; ++j) {
      double sum = 0.0;
      for (size_t q = 0; q < g.nodes.size(); ++q)
        sum += g.weights[q] * legendre01(i, a + (b - a) * g.nodes[q]) * legendre01(j, g.nodes[q]);
      m[static_cast<size_t>(i * order + j)] = sum;
    }
  return m;
}

template <class T>
void projectGeneric(BasisKind kind, int order, std::span<const T> values, T zero,
                    std::array<T, kMaxBasisFunctions>& out) {
  const GaussRule g = gaussLegendre(order);
  if (values.size() != static_cast<size_t>(order * order))
    throw std::logic_error("projectSamples: expected order² samples");
  out.fill(zero);
  const int n = basisSize(kind);
  for (int i = 0; i < order; ++i)
    for (int j = 0; j < order; ++j) {
      const double w = g.weights[i] * g.weights[j];
      const BasisValues phi = basisValues(kind, g.nodes[i], g.nodes[j]);
      const T& value = values[static_cast<size_t>(i * order + j)];
      for (int k = 0; k < n; ++k) out[k] += (w * phi[k]) * value;
    }
}

// M1: one constant per element. Its value is the element's mean, so evaluation needs no sum.
class HaarBasis final : public Basis {
 public:
  BasisKind kind() const override { return BasisKind::haar; }
  std::string_view name() const override { return "haar"; }
  int order() const override { return 1; }
  int quadratureOrder(int requested) const override { return requested; }
  BasisValues values(double, double) const override {
    BasisValues phi{};
    phi[0] = 1.0;
    return phi;
  }
  Rgb evaluate(const Coeffs& c, double, double) const override { return c[0]; }
  double evaluate(const BasisValues& c, double, double) const override { return c[0]; }
};

// M2 (order 2: bilinear) and M3 (order 3: biquadratic).
class LegendreBasis final : public Basis {
 public:
  constexpr LegendreBasis(BasisKind kind, std::string_view name, int order) : kind_(kind), name_(name), order_(order) {}
  BasisKind kind() const override { return kind_; }
  std::string_view name() const override { return name_; }
  int order() const override { return order_; }
  int quadratureOrder(int requested) const override {
    // More points than functions per axis, or the projection interpolates the samples and the
    // oracle's projection error is always zero; and an odd count, so the element's centre is
    // sampled (an even rule misses a peak smaller than the element there: a point light over a
    // large floor). M2: 3, M3: 5.
    const int order = std::max(requested, order_ + 1);
    return order % 2 == 1 ? order : order + 1;
  }
  BasisValues values(double u, double v) const override {
    BasisValues phi{};
    std::array<double, kMaxBasisOrder> pu{}, pv{};
    for (int i = 0; i < order_; ++i) {
      pu[i] = legendre01(i, u);
      pv[i] = legendre01(i, v);
    }
    for (int i = 0; i < order_; ++i)
      for (int j = 0; j < order_; ++j) phi[static_cast<size_t>(i * order_ + j)] = pu[i] * pv[j];
    return phi;
  }
  Rgb evaluate(const Coeffs& c, double u, double v) const override {
    const BasisValues phi = values(u, v);
    Rgb sum(0.0);
    for (int k = 0; k < size(); ++k) sum += phi[k] * c[k];
    return sum;
  }
  double evaluate(const BasisValues& c, double u, double v) const override {
    const BasisValues phi = values(u, v);
    double sum = 0.0;
    for (int k = 0; k < size(); ++k) sum += phi[k] * c[k];
    return sum;
  }

 private:
  BasisKind kind_;
  std::string_view name_;
  int order_;
};

constinit const HaarBasis kHaar;
constinit const LegendreBasis kLinear(BasisKind::linear, "linear", 2);
constinit const LegendreBasis kQuadratic(BasisKind::quadratic, "quadratic", 3);

}  // namespace

const Basis& Basis::of(BasisKind kind) {
  switch (kind) {
    case BasisKind::haar: return kHaar;
    case BasisKind::linear: return kLinear;
    case BasisKind::quadratic: return kQuadratic;
  }
  return kHaar;
}

const Basis* Basis::named(std::string_view name) {
  if (name == "haar" || name == "m1") return &kHaar;
  if (name == "linear" || name == "m2") return &kLinear;
  if (name == "quadratic" || name == "m3") return &kQuadratic;
  return nullptr;
}

std::optional<BasisKind> basisFromName(std::string_view name) {
  const Basis* basis = Basis::named(name);
  return basis ? std::optional(basis->kind()) : std::nullopt;
}

double legendre01(int degree, double x) {
  const double y = 2.0 * x - 1.0;
  switch (degree) {
    case 0: return 1.0;
    case 1: return std::sqrt(3.0) * y;
    case 2: return std::sqrt(5.0) * 0.5 * (3.0 * y * y - 1.0);
  }
  throw std::logic_error("legendre01: degree above 2");
}

BasisValues projectSamples(BasisKind kind, int order, std::span<const double> values) {
  BasisValues out{};
  projectGeneric<double>(kind, order, values, 0.0, out);
  return out;
}

Coeffs projectSamples(BasisKind kind, int order, std::span<const Rgb> values) {
  Coeffs out{};
  projectGeneric<Rgb>(kind, order, values, Rgb(0.0), out);
  return out;
}

Transfer::Transfer(BasisKind kind, const FrameRect& parent, const FrameRect& child)
    : order_(basisOrder(kind)),
      area_ratio_(((child.s1 - child.s0) * (child.t1 - child.t0)) /
                  ((parent.s1 - parent.s0) * (parent.t1 - parent.t0))),
      mu_(spanMatrix(order_, localU(parent, child.s0), localU(parent, child.s1))),
      mv_(spanMatrix(order_, localV(parent, child.t0), localV(parent, child.t1))) {}

Coeffs Transfer::push(const Coeffs& parent) const {
  Coeffs child{};
  child.fill(Rgb(0.0));
  const int p = order_;
  for (int i = 0; i < p; ++i)
    for (int k = 0; k < p; ++k) {
      const Rgb& c = parent[static_cast<size_t>(i * p + k)];
      for (int j = 0; j < p; ++j)
        for (int l = 0; l < p; ++l) child[static_cast<size_t>(j * p + l)] += (mu_[i * p + j] * mv_[k * p + l]) * c;
    }
  return child;
}

void Transfer::pullAdd(const Coeffs& child, Coeffs& parent) const {
  const int p = order_;
  for (int i = 0; i < p; ++i)
    for (int k = 0; k < p; ++k) {
      Rgb sum(0.0);
      for (int j = 0; j < p; ++j)
        for (int l = 0; l < p; ++l) sum += (mu_[i * p + j] * mv_[k * p + l]) * child[static_cast<size_t>(j * p + l)];
      parent[static_cast<size_t>(i * p + k)] += area_ratio_ * sum;
    }
}

}  // namespace rad

namespace rad {

double projectionError(BasisKind kind, int order, std::span<const double> values, const BasisValues& c) {
  const GaussRule g = gaussLegendre(order);
  double sum = 0.0;
  for (int i = 0; i < order; ++i)
    for (int j = 0; j < order; ++j) {
      const double d = values[static_cast<size_t>(i * order + j)] - evaluate(kind, c, g.nodes[i], g.nodes[j]);
      sum += g.weights[i] * g.weights[j] * d * d;
    }
  return std::sqrt(sum);
}

}  // namespace rad
