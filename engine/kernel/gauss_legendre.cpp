#include "engine/kernel/gauss_legendre.h"

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rad {
namespace {

constexpr int kMaxPoints = 16;

struct Rules {
  std::array<std::array<double, kMaxPoints>, kMaxPoints + 1> nodes{};
  std::array<std::array<double, kMaxPoints>, kMaxPoints + 1> weights{};

  Rules() {
    for (int n = 1; n <= kMaxPoints; ++n) computeRule(n);
  }

  // Roots of P_n by Newton from Chebyshev guesses; weights 2 / ((1 − x²) P_n'(x)²),
  // mapped from [−1, 1] to [0, 1].
  void computeRule(int n) {
    for (int i = 0; i < n; ++i) {
      double x = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
      double derivative = 1.0;
      for (int iteration = 0; iteration < 100; ++iteration) {
        double p0 = 1.0, p1 = x;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        const double pn = n == 1 ? x : p1;
        const double pn_1 = n == 1 ? 1.0 : p0;
        derivative = n * (x * pn - pn_1) / (x * x - 1.0);
        const double step = pn / derivative;
        x -= step;
        if (std::abs(step) < 1e-16) break;
      }
      const double w = 2.0 / ((1.0 - x * x) * derivative * derivative);
      nodes[n][i] = 0.5 * (1.0 - x);
      weights[n][i] = 0.5 * w;
    }
  }
};

const Rules& rules() {
  static const Rules instance;
  return instance;
}

}  // namespace

GaussRule gaussLegendre(int n) {
  if (n < 1 || n > kMaxPoints) throw std::out_of_range("Gauss-Legendre order must be 1..16");
  const Rules& r = rules();
  return {std::span<const double>(r.nodes[n].data(), n),
          std::span<const double>(r.weights[n].data(), n)};
}

}  // namespace rad
