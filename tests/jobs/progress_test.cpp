// The time-left estimate and the progress file a bake writes for the runner.
#include "jobs/progress.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace rad::jobs {
namespace {

TEST(Progress, EstimateIsExactOnAGeometricConvergence) {
  // unshot(t) = exp(-0.5 t): reaching 1e-3 from unshot(4) takes ln(1e-3)/-0.5 - 4 seconds.
  std::vector<SeriesPoint> series;
  for (int i = 0; i <= 8; ++i) series.push_back({0.5 * i, std::exp(-0.5 * 0.5 * i)});
  const auto left = estimateSecondsLeft(series, 1e-3);
  ASSERT_TRUE(left);
  EXPECT_NEAR(*left, std::log(1e-3) / -0.5 - 4.0, 1e-9);
}

TEST(Progress, NoEstimateWhileNotConverging) {
  EXPECT_FALSE(estimateSecondsLeft({{0, 0.5}, {1, 0.5}, {2, 0.5}}, 0.01));
  EXPECT_FALSE(estimateSecondsLeft({{0, 0.5}}, 0.01));
  EXPECT_EQ(estimateSecondsLeft({{0, 0.5}, {1, 0.1}, {2, 0.005}}, 0.01).value_or(-1), 0.0);
}

TEST(Progress, TrackerWritesPhaseSeriesAndTarget) {
  const auto dir = test::freshTempDir("progress_file");
  const auto file = dir / "progress.json";
  ProgressTracker tracker(file, 0.01);
  tracker.update({"import", 0.0, 1.0, 0, 0});
  tracker.update({"solve", 0.1, 0.5, 10, 1});
  tracker.finish();
  std::ifstream in(file);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["phase"], "done");
  EXPECT_EQ(j["target_residual"], 0.01);
  EXPECT_EQ(j["unshot_fraction"], 0.5);
  EXPECT_EQ(j["elements"], 10);
  ASSERT_EQ(j["series"].size(), 1u);
  EXPECT_FALSE(std::filesystem::exists(dir / "progress.json.tmp"));
}

}  // namespace
}  // namespace rad::jobs
