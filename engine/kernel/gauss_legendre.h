#pragma once
// Gauss–Legendre nodes and weights on [0, 1].
#include <span>

namespace rad {

struct GaussRule {
  std::span<const double> nodes;    // in (0, 1)
  std::span<const double> weights;  // sum to 1
};

// n in [1, 16]; the rules are computed once (Newton on the Legendre polynomial) and shared.
GaussRule gaussLegendre(int n);

}  // namespace rad
