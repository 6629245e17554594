// `--memory-budget`: a bake under a budget that binds stays within 10% of it (resident memory
// sampled from outside the process and the kernel's own peak), converges, and reads what an
// unbounded bake reads at the calculation points; a budget the scene cannot fit is refused at
// once, saying how much it needs.
#include "jobs/process.h"
#include "tests/scenes/building_generator.h"
#include "tests/scenes/work_plane.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

namespace rad {
namespace {

namespace fs = std::filesystem;

struct SampledRun {
  int status = -1;
  uint64_t sampled_peak_bytes = 0;  // VmRSS read every 2 ms from this process
};

SampledRun runSampled(const std::vector<std::string>& argv, const fs::path& log) {
  jobs::ChildProcess child(argv, fs::current_path(), log);
  SampledRun run;
  while (true) {
    run.sampled_peak_bytes = std::max(run.sampled_peak_bytes, jobs::residentBytes(child.pid()));
    if (const auto status = child.wait()) {
      run.status = *status;
      return run;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

nlohmann::json readJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::string readText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class MemoryBudget : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::freshTempDir("memory_budget");
    scenes::BuildingSpec spec;
    spec.seed = 3;
    spec.target_triangles = 1500;
    const scenes::Building building = scenes::planBuilding(spec);
    scenes::writeBuildingGlb(building, dir_ / "building.glb");
    // The nightly quick bake's oracle: a tenth of the default's refinement, a minute's bake.
    std::ofstream(dir_ / "spec.json") << R"({"oracle_tolerance": 0.002, "passes": 1})";
    std::ofstream points(dir_ / "points.csv");
    points << "x,y,z,nx,ny,nz\n";
    for (const auto& room : building.rooms) {
      if (room.sealed) continue;
      const auto c = room.centre(0.8);
      points << c.x << ',' << c.y << ',' << c.z << ",0,1,0\n";
    }
  }

  // `checkpoint_interval` "0": the store in memory, so the budget freezes the mesh; above 0 the
  // SQLite store, and the budget's mesh share is the paged solve's cache.
  std::vector<std::string> bakeArgs(const std::string& out, const std::string& budget,
                                    const std::string& checkpoint_interval = "0") const {
    return {RADIOSITY_CLI,  "bake", (dir_ / "building.glb").string(), "--out", (dir_ / out).string(),
            "--points",     (dir_ / "points.csv").string(), "--config", (dir_ / "spec.json").string(),
            "--residual", "0.1", "--threads", "1",
            "--checkpoint-interval", checkpoint_interval, "--memory-budget", budget};
  }

  // A budget whose mesh share is about a third of the mesh an unbounded bake took: the outputs
  // take an eighth of it, the glb writer's share and the previews' 4 MiB, the SQLite store's cache
  // and mapped window another eighth, a 512² page 3.25 MiB.
  static long long thirdOfTheMeshBudgetMib(const nlohmann::json& wide_budget, bool sqlite = false) {
    const double base = wide_budget.at("measured_base_bytes").get<double>();
    const double mesh = wide_budget.at("mesh_bytes").get<double>();
    const double glb = wide_budget.at("glb_writer_bytes").get<double>();
    const double left = sqlite ? 6.0 / 8.0 : 7.0 / 8.0;
    return static_cast<long long>(std::ceil((base + 3.25 * 1048576.0 + 4.0 * 1048576.0 + glb + 1.5 * mesh / 3.0) / left / 1048576.0));
  }

  fs::path dir_;
};

TEST_F(MemoryBudget, ABindingBudgetHoldsTheResidentMemoryAndKeepsThePointsIlluminance) {
  // A budget far above the scene's needs changes nothing (the page is the atlas's own): the reference,
  // and the measured memory the binding budget is sized from.
  const SampledRun wide = runSampled(bakeArgs("wide", "64GiB"), dir_ / "wide.log");
  ASSERT_EQ(wide.status, 0) << readText(dir_ / "wide.log");
  const auto wide_report = readJson(dir_ / "wide/report.json");
  const auto& wide_budget = wide_report.at("memory").at("budget");
  ASSERT_FALSE(wide_budget.at("mesh_frozen").get<bool>());
  ASSERT_EQ(wide_budget.at("direct_coarsening").get<double>(), 1.0);
  const std::vector<double> reference = test::readLuxColumn(dir_ / "wide/illuminance.csv");
  ASSERT_GE(reference.size(), 3u);

  const long long budget_mib = thirdOfTheMeshBudgetMib(wide_budget);
  const SampledRun tight = runSampled(bakeArgs("tight", std::to_string(budget_mib) + "MiB"), dir_ / "tight.log");
  ASSERT_EQ(tight.status, 0) << readText(dir_ / "tight.log");
  const auto report = readJson(dir_ / "tight/report.json");
  const auto& plan = report.at("memory").at("budget");
  const double budget = plan.at("budget_bytes").get<double>();
  EXPECT_EQ(budget, budget_mib * 1048576.0);
  // The budget binds: the mesh is coarser than the unbounded one, and the report says why.
  EXPECT_TRUE(plan.at("direct_coarsening").get<double>() > 1.0 || plan.at("mesh_frozen").get<bool>()) << plan;
  EXPECT_LT(report.at("result").at("elements").get<double>(), wide_report.at("result").at("elements").get<double>());
  EXPECT_NE(readText(dir_ / "tight.log").find("memory budget of " + std::to_string(budget_mib) + " MiB"),
            std::string::npos);
  EXPECT_TRUE(report.at("result").at("converged").get<bool>());
  EXPECT_LE(double(tight.sampled_peak_bytes), 1.1 * budget) << "sampled from outside";
  EXPECT_LE(report.at("memory").at("peak_rss_bytes").get<double>(), 1.1 * budget) << "getrusage";
  // The coarser mesh moves the lit rooms' points a little; 2% is the bound (1% holds for a
  // store four times the budget, out of core: tests/bench/store_budget).
  const std::vector<double> lux = test::readLuxColumn(dir_ / "tight/illuminance.csv");
  ASSERT_EQ(lux.size(), reference.size());
  double worst = 0.0;
  for (size_t i = 0; i < lux.size(); ++i) {
    ASSERT_TRUE(std::isfinite(lux[i]));
    EXPECT_NEAR(lux[i], reference[i], 0.02 * reference[i]) << "point " << i;
    worst = std::max(worst, std::abs(lux[i] / reference[i] - 1.0));
  }
  std::cout << "budget " << budget_mib << " MiB: peak " << double(tight.sampled_peak_bytes) / 1048576.0
            << " MiB sampled, " << report.at("memory").at("peak_rss_bytes").get<double>() / 1048576.0
            << " MiB getrusage (unbounded " << double(wide.sampled_peak_bytes) / 1048576.0 << "); elements "
            << report.at("result").at("elements") << " of " << wide_report.at("result").at("elements")
            << ", direct coarsening " << plan.at("direct_coarsening") << ", mesh frozen " << plan.at("mesh_frozen")
            << "; worst point " << 100.0 * worst << "% off\n";
}

TEST_F(MemoryBudget, WithTheSqliteStoreTheBudgetPagesTheWholeMeshInsteadOfCoarseningIt) {
  // The reference opens the SQLite store too, so its measured base is the paged bake's.
  const SampledRun wide = runSampled(bakeArgs("wide", "64GiB", "1000"), dir_ / "wide.log");
  ASSERT_EQ(wide.status, 0) << readText(dir_ / "wide.log");
  const auto wide_report = readJson(dir_ / "wide/report.json");
  const auto& wide_budget = wide_report.at("memory").at("budget");
  const std::vector<double> reference = test::readLuxColumn(dir_ / "wide/illuminance.csv");
  ASSERT_GE(reference.size(), 3u);

  // The shooting order of the unbounded bake (locality window 0), so the same mesh and light.
  std::ofstream(dir_ / "paged.json") << R"({"oracle_tolerance": 0.002, "passes": 1, "locality_window": 0})";
  const long long budget_mib = thirdOfTheMeshBudgetMib(wide_budget, true);
  std::vector<std::string> args = bakeArgs("paged", std::to_string(budget_mib) + "MiB", "1000");
  *(std::find(args.begin(), args.end(), "--config") + 1) = (dir_ / "paged.json").string();
  const SampledRun paged = runSampled(args, dir_ / "paged.log");
  ASSERT_EQ(paged.status, 0) << readText(dir_ / "paged.log");
  const auto report = readJson(dir_ / "paged/report.json");
  const auto& plan = report.at("memory").at("budget");
  const auto& cache = report.at("memory").at("mesh_cache");
  ASSERT_TRUE(cache.is_object()) << report.at("memory");
  // The whole mesh, not a coarser one: the hierarchies beyond the share were in the store.
  EXPECT_FALSE(plan.at("mesh_frozen").get<bool>()) << plan;
  EXPECT_EQ(plan.at("direct_coarsening").get<double>(), 1.0);
  EXPECT_EQ(report.at("result").at("elements"), wide_report.at("result").at("elements"));
  EXPECT_EQ(cache.at("limit_bytes").get<double>(), plan.at("mesh_limit_bytes").get<double>());
  EXPECT_GT(plan.at("mesh_bytes").get<double>(), plan.at("mesh_limit_bytes").get<double>()) << plan;
  EXPECT_GT(cache.at("evictions").get<double>(), 0.0);
  EXPECT_GT(cache.at("outputs").at("misses").get<double>(), 0.0);
  const double budget = plan.at("budget_bytes").get<double>();
  EXPECT_LE(double(paged.sampled_peak_bytes), 1.1 * budget) << "sampled from outside";
  EXPECT_LE(report.at("memory").at("peak_rss_bytes").get<double>(), 1.1 * budget) << "getrusage";
  const std::vector<double> lux = test::readLuxColumn(dir_ / "paged/illuminance.csv");
  ASSERT_EQ(lux.size(), reference.size());
  for (size_t i = 0; i < lux.size(); ++i) EXPECT_NEAR(lux[i], reference[i], 1e-9 * reference[i]) << "point " << i;
  std::cout << "paged budget " << budget_mib << " MiB: peak " << double(paged.sampled_peak_bytes) / 1048576.0
            << " MiB sampled (unbounded " << double(wide.sampled_peak_bytes) / 1048576.0 << "); mesh "
            << plan.at("mesh_bytes").get<double>() / 1048576.0 << " MiB modelled, share "
            << plan.at("mesh_limit_bytes").get<double>() / 1048576.0 << " MiB, store "
            << report.at("memory").at("store_bytes").get<double>() / 1048576.0 << " MiB; hit rate "
            << cache.at("hit_rate") << "\n";
}

// Checkpoints off, the mesh needs room to refine in memory; on, it pages to the SQLite store and
// needs only a least cache, but the store's own cache and mapped window. Either way, what the
// refusal says is needed is enough.
TEST_F(MemoryBudget, ABudgetTheSceneCannotFitIsRefusedAtOnceSayingWhatItNeeds) {
  for (const std::string checkpoints : {"0", "1000"}) {
    SCOPED_TRACE("checkpoint interval " + checkpoints);
    const SampledRun run = runSampled(bakeArgs("small" + checkpoints, "8MiB", checkpoints), dir_ / "small.log");
    ASSERT_TRUE(WIFEXITED(run.status));
    EXPECT_NE(WEXITSTATUS(run.status), 0);
    const std::string log = readText(dir_ / "small.log");
    EXPECT_NE(log.find("building.glb: a memory budget of 8 MiB is too small"), std::string::npos) << log;
    const auto at = log.find("needs at least ");
    ASSERT_NE(at, std::string::npos) << log;
    EXPECT_GT(std::stod(log.substr(at + 15)), 8.0);
    EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
    EXPECT_FALSE(fs::exists(dir_ / ("small" + checkpoints) / "report.json"));
    // That budget is not refused, and holds (the direct pass only; 1 MiB more for what a second
    // process's measured base may differ by).
    const int mib = std::stoi(log.substr(at + 15)) + 1;
    std::vector<std::string> args = bakeArgs("least" + checkpoints, std::to_string(mib) + "MiB", checkpoints);
    args.insert(args.end(), {"--residual", "1"});
    const SampledRun least = runSampled(args, dir_ / "least.log");
    EXPECT_EQ(least.status, 0) << readText(dir_ / "least.log");
    // Paged or frozen in memory, the least budget holds the peak too. Before the preview image
    // went to single precision and glibc was made to give freed blocks back, the frozen bake
    // peaked 11% over its least (23 MiB: 25.4 sampled), the paged one 11.7% (23: 25.7).
    EXPECT_LE(double(least.sampled_peak_bytes), 1.1 * mib * 1048576.0) << "sampled from outside";
    std::cout << "checkpoint interval " << checkpoints << ": least budget " << mib << " MiB, peak "
              << double(least.sampled_peak_bytes) / 1048576.0 << " MiB sampled\n";
  }
}

}  // namespace
}  // namespace rad
