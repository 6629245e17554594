// The kernel's form factors against Howell's catalogue of closed forms.
#include "engine/kernel/form_factor.h"
#include "engine/kernel/gauss_legendre.h"
#include "tests/engine/scene_fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace rad {
namespace {

std::vector<Vec3> square(double z, double size, bool facing_down) {
  std::vector<Vec3> s = {{0, 0, z}, {size, 0, z}, {size, size, z}, {0, size, z}};
  if (facing_down) std::reverse(s.begin(), s.end());
  return s;
}

TEST(FormFactor, GaussLegendreIntegratesPolynomialsExactly) {
  for (int n = 1; n <= 16; ++n) {
    const GaussRule g = gaussLegendre(n);
    for (int degree = 0; degree <= 2 * n - 1; ++degree) {
      double sum = 0.0;
      for (int i = 0; i < n; ++i) sum += g.weights[i] * std::pow(g.nodes[i], degree);
      EXPECT_NEAR(sum, 1.0 / (degree + 1), 1e-13) << "n=" << n << " degree=" << degree;
    }
  }
}

// The kernel's own arctangent against libm's, over the angles an edge can subtend (y >= 0) and
// over magnitudes from millimetres squared to kilometres squared.
TEST(FormFactor, AngleFromSinCosAgreesWithAtan2) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(0.0, std::numbers::pi), exponent(-12.0, 12.0);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double g = angle(rng), r = std::pow(10.0, exponent(rng));
    const double y = r * std::sin(g), x = r * std::cos(g);
    const double expected = std::atan2(y, x);
    worst = std::max(worst, std::abs(angleFromSinCos(y, x) - expected) / std::max(expected, 1e-300));
  }
  EXPECT_LT(worst, 4.5e-16);  // 2 ulp
  for (const double tiny : {1e-300, 1e-18, 1e-9})
    for (const double x : {1.0, -1.0, 0.66, -0.66, 1.0 / 0.66}) {
      EXPECT_NEAR(angleFromSinCos(tiny, x), std::atan2(tiny, x), 4.5e-16 * std::abs(std::atan2(tiny, x)) + 1e-300)
          << tiny << " " << x;
      EXPECT_NEAR(angleFromSinCos(x > 0 ? x : -x, tiny), std::atan2(std::abs(x), tiny), 1e-15);
    }
  EXPECT_EQ(angleFromSinCos(0.0, 0.0), 0.0);
  EXPECT_EQ(angleFromSinCos(0.0, 2.0), 0.0);
  EXPECT_NEAR(angleFromSinCos(0.0, -2.0), std::numbers::pi, 1e-16);
  EXPECT_NEAR(angleFromSinCos(3.0, 0.0), std::numbers::pi / 2, 1e-16);
  EXPECT_NEAR(angleFromSinCos(1.0, 1.0), std::numbers::pi / 4, 1e-16);
  EXPECT_TRUE(std::isnan(angleFromSinCos(std::nan(""), 1.0)));
}

TEST(FormFactor, DifferentialElementToCoaxialDisk) {
  for (const auto& [r, h] : std::vector<std::pair<double, double>>{{1.0, 1.0}, {0.5, 2.0}, {3.0, 0.2}}) {
    std::vector<Vec3> disk;
    const int n = 2048;
    // Facing down (−z): clockwise seen from above.
    for (int k = n - 1; k >= 0; --k) {
      const double a = 2.0 * std::numbers::pi * k / n;
      disk.push_back({r * std::cos(a), r * std::sin(a), h});
    }
    const double expected = r * r / (r * r + h * h);
    const double f = pointPolygonFormFactor({0, 0, 0}, {0, 0, 1}, disk, {0, 0, -1});
    EXPECT_NEAR(f / expected, 1.0, 5e-3) << "r=" << r << " h=" << h;
  }
}

TEST(FormFactor, DifferentialElementToParallelRectangleThroughCorner) {
  const double f = pointPolygonFormFactor({0, 0, 0}, {0, 0, 1}, square(1.0, 1.0, true), {0, 0, -1});
  EXPECT_NEAR(f / 0.13853, 1.0, 5e-3);
  EXPECT_NEAR(f / test::cornerFormFactor(1, 1, 1), 1.0, 1e-9);
}

TEST(FormFactor, BackOfEmitterAndBelowHorizonGetNothing) {
  // Receiver above the emitter's plane but the emitter faces down: it cannot see the back.
  EXPECT_EQ(pointPolygonFormFactor({0.5, 0.5, 2}, {0, 0, -1}, square(1.0, 1.0, true), {0, 0, -1}), 0.0);
  // Emitter entirely below the receiver's horizon.
  EXPECT_EQ(pointPolygonFormFactor({0.5, 0.5, 2}, {0, 0, 1}, square(1.0, 1.0, false), {0, 0, 1}), 0.0);
}

TEST(FormFactor, PerpendicularWallAgainstDirectIntegration) {
  // A vertical wall seen from a floor point, and a wall crossing the receiver's horizon,
  // against a fine midpoint sum of cos θ₁ cos θ₂ / (π r²) (independent of Lambert's formula).
  const std::vector<Vec3> wall = {{-0.3, 1, -0.5}, {-0.3, 1, 1}, {1, 1, 1}, {1, 1, -0.5}};  // facing −y
  const Vec3 x(0, 0, 0), n(0, 0, 1), wall_normal(0, -1, 0);
  const int steps = 1500;
  double reference = 0.0;
  for (int i = 0; i < steps; ++i)
    for (int j = 0; j < steps; ++j) {
      const Vec3 y(-0.3 + 1.3 * (i + 0.5) / steps, 1.0, -0.5 + 1.5 * (j + 0.5) / steps);
      const Vec3 d = y - x;
      const double r2 = glm::dot(d, d);
      const double cos1 = std::max(0.0, glm::dot(n, d)) / std::sqrt(r2);
      const double cos2 = std::max(0.0, -glm::dot(wall_normal, d)) / std::sqrt(r2);
      reference += cos1 * cos2 / (std::numbers::pi * r2) * (1.3 / steps) * (1.5 / steps);
    }
  const double f = pointPolygonFormFactor(x, n, wall, wall_normal);
  EXPECT_NEAR(f / reference, 1.0, 1e-4);
}

TEST(FormFactor, ClosedBoxSumsToOneEverywhere) {
  // Inside a closed cube the five other faces cover the whole hemisphere: Σ F = 1 exactly,
  // also next to an edge and a corner, where the kernel is near-singular.
  for (const Vec3 x : {Vec3(0.5, 0.0, 0.5), Vec3(0.01, 0.0, 0.01), Vec3(1e-5, 0.0, 0.5), Vec3(1e-6, 0.0, 1e-6)}) {
    const Vec3 n(0, 1, 0);
    const std::vector<std::vector<Vec3>> faces = {
        {{0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}},  // ceiling
        {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},  // z = 0
        {{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}},  // z = 1
        {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}},  // x = 0
        {{1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0}},  // x = 1
    };
    const std::vector<Vec3> normals = {{0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}};
    double sum = 0.0;
    for (size_t i = 0; i < faces.size(); ++i) sum += pointPolygonFormFactor(x, n, faces[i], normals[i]);
    EXPECT_NEAR(sum, 1.0, 1e-9) << x.x << "," << x.z;
    EXPECT_LE(sum, 1.0 + 1e-12);
  }
}

}  // namespace
}  // namespace rad
