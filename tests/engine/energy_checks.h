#pragma once
// The energy statistics a wrong kernel moves: each shot's raw form-factor sum, taken before the
// rescale that keeps a shot from creating light (the delivered sum is at most 1 by construction,
// so asserting it checks nothing).
#include "engine/solver/solve_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>

namespace rad::test {

// In a closed room every shooter is enclosed and sends all its light somewhere: every shot's raw
// sum is 1 within `tolerance` (1%: the quadrature next to the shared edges).
inline void expectClosedRoomSums(const SolveStats& s, double tolerance = 0.01) {
  ASSERT_FALSE(s.shot_sums.empty()) << "no shot recorded its form-factor sum";
  EXPECT_GT(s.enclosed_shots, 0u);
  EXPECT_LT(s.max_closure_deficit, tolerance);
  EXPECT_LE(s.max_raw_form_factor_sum, 1.0 + tolerance);
  size_t open = 0, off = 0;
  double worst = 1.0;
  for (const SolveStats::ShotSum& shot : s.shot_sums) {
    open += !shot.enclosed;
    if (std::abs(shot.raw_sum - 1.0) > tolerance) ++off;
    if (std::abs(shot.raw_sum - 1.0) > std::abs(worst - 1.0)) worst = shot.raw_sum;
  }
  EXPECT_EQ(open, 0u) << "shots of a closed room that were not enclosed";
  EXPECT_EQ(off, 0u) << off << " of " << s.shot_sums.size() << " shots' raw sums are off 1 by more than "
                     << tolerance << " (worst " << worst << ")";
}

// The raw sum of `surface`'s first recorded shot (-1 when it has none).
inline double firstShotSum(const SolveStats& s, uint32_t surface) {
  for (const SolveStats::ShotSum& shot : s.shot_sums)
    if (shot.surface == surface) return shot.raw_sum;
  return -1.0;
}

}  // namespace rad::test
