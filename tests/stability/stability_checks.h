#pragma once
// Shared checks of the numerical-stability suite: the closed forms the cases
// are held to, and the scan of a solution for values that are not finite numbers. The scenes
// themselves come from tests/engine/scene_fixtures.h and are solved by tests/engine/solved_scene.h.
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/solved_scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace rad::test {

// Mean surface illuminance of a closed room of inner area `area` and uniform reflectance `rho`
// lit by `flux` lumens: every lumen is absorbed at last, so Φ = (1 − ρ) · E_mean · S.
inline double closedRoomMeanLux(double flux, double area, double rho) { return flux / (area * (1.0 - rho)); }

// Inner area of the axis-aligned box of edges a, b, c.
inline double boxArea(double a, double b, double c) { return 2.0 * (a * b + a * c + b * c); }

// Illuminance everywhere in a closed box of uniform luminance `le` and reflectance `rho` (the
// furnace): each point sees the box's radiosity B = π·Le + ρ·E all round, so E = B and
// E = π·Le / (1 − ρ).
inline double furnaceLux(double le, double rho) { return std::numbers::pi * le / (1.0 - rho); }

// What a case measured, on its own line, so that a run of the suite is its report.
inline void reportMeasured(const std::string& what, double measured, double reference) {
  std::printf("[ measured ] %s: %.9g (reference %.9g, ratio %.6f)\n", what.c_str(), measured, reference,
              measured / reference);
}

// Every element's irradiance, radiosity and unshot radiosity is a finite number. Returns the
// largest leaf irradiance (luminance, lux) so a case can bound it by its closed form.
inline double expectFiniteSolution(const Solution& s) {
  double max_leaf = 0.0;
  size_t bad = 0;
  for (const SurfaceHierarchy& h : s.hierarchies)
    for (const Element& e : h.elements) {
      for (const Rgb& v : {e.irradiance, e.radiosity, e.unshot})
        for (int c = 0; c < 3; ++c)
          if (!std::isfinite(v[c])) ++bad;
      if (e.isLeaf() && std::isfinite(luminance(e.irradiance))) max_leaf = std::max(max_leaf, luminance(e.irradiance));
    }
  EXPECT_EQ(bad, 0u) << "element values that are not finite numbers";
  return max_leaf;
}

// The energy accounting every stable solve keeps: no shot raises the total unshot power. (The
// delivered form-factor sum is at most 1 by construction; the closed forms each test compares
// with are what a wrong kernel moves.)
inline void expectEnergyKept(const SolveStats& stats) {
  EXPECT_LE(stats.max_power_created_lm, 0.0);
  EXPECT_TRUE(std::isfinite(stats.injected_flux_lm));
}

}  // namespace rad::test
