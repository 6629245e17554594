// `radiosity resume`: a bake killed with SIGKILL at random moments and resumed each time ends
// with the uninterrupted bake's answer, and its checkpoint file is readable after every kill.
#include "jobs/process.h"
#include "storage/sqlite_store.h"
#include "tests/scenes/classroom_circuits.h"
#include "tests/scenes/work_plane.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

namespace rad {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const fs::path kScene = fs::path(RADIOSITY_TEST_DATA) / "scenes/cornell_box.gltf";

void writePoints(const fs::path& path) {
  std::ofstream out(path);
  out << "x,y,z,nx,ny,nz\n";
  for (const auto& p : test::workPlanePoints(kScene, 0.001, 5, 5, 0.05))
    out << p.position.x << ',' << p.position.y << ',' << p.position.z << ",0,1,0\n";
}

std::vector<std::string> bakeArgs(const fs::path& out, const fs::path& points, const std::vector<std::string>& extra) {
  std::vector<std::string> args{RADIOSITY_CLI, "bake", kScene.string(), "--out", out.string(), "--points", points.string(),
                                "--residual", "0.001", "--checkpoint-interval", "0.1"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// Runs the command; kills it after `kill_after` (when it is still running). Returns whether it
// ran to its end, and its exit status then.
std::pair<bool, int> runOrKill(const std::vector<std::string>& argv, const fs::path& log,
                               std::optional<std::chrono::milliseconds> kill_after) {
  jobs::ChildProcess child(argv, fs::current_path(), log);
  const auto t0 = Clock::now();
  while (true) {
    if (const auto status = child.wait()) return {true, *status};
    if (kill_after && Clock::now() - t0 >= *kill_after) {
      child.kill(SIGKILL);
      child.wait(true);
      return {false, 0};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// `extra`: more bake flags, the same for the uninterrupted bake (into dir/whole) and the killed one.
void killAndResume(const fs::path& dir, const std::vector<std::string>& extra) {
  const fs::path points = dir / "points.csv";
  writePoints(points);

  const auto t_whole = Clock::now();
  const auto [whole_ended, whole_status] = runOrKill(bakeArgs(dir / "whole", points, extra), dir / "whole.log", std::nullopt);
  const auto whole = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t_whole);
  ASSERT_TRUE(whole_ended);
  ASSERT_EQ(whole_status, 0);
  const std::vector<double> reference = test::readLuxColumn(dir / "whole/illuminance.csv");
  ASSERT_EQ(reference.size(), 25u);

  // Kill moments from a fixed seed, each a random 5% to 20% of the uninterrupted bake's time:
  // in the import, the direct pass, the shots or the outputs. When the machine runs faster now
  // than it did for the uninterrupted bake and the bake ends before the third kill, the scenario
  // starts again with moments half as long.
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> fraction(0.05, 0.2);
  fs::path out;
  int kills = 0;
  bool ended = false;
  int status = -1;
  double scale = 1.0;
  for (int round = 0; round < 4 && kills < 3; ++round, scale *= 0.5) {
    const auto moment = [&] {
      return std::chrono::milliseconds(
          std::max<int64_t>(1, static_cast<int64_t>(scale * fraction(rng) * static_cast<double>(whole.count()))));
    };
    out = dir / ("killed" + std::to_string(round));
    kills = 0;
    ended = false;
    for (int run = 0; run < 10 && !ended; ++run) {
      const auto argv = run == 0 ? bakeArgs(out, points, extra) : std::vector<std::string>{RADIOSITY_CLI, "resume", out.string()};
      std::tie(ended, status) = runOrKill(argv, dir / ("round" + std::to_string(round) + "_run" + std::to_string(run) + ".log"),
                                          run < 5 ? std::optional(moment()) : std::nullopt);
      if (!ended) {
        ++kills;
        // Whatever the moment, the checkpoint reopens and every record's checksum holds.
        if (fs::exists(out / "checkpoint.sqlite")) {
          const storage::SqliteStore store(out / "checkpoint.sqlite");
          EXPECT_NO_THROW(store.verify()) << "after kill " << kills;
        }
      }
    }
  }
  ASSERT_TRUE(ended);
  ASSERT_EQ(status, 0) << "the last resume failed";
  EXPECT_GE(kills, 3);
  const std::vector<double> resumed = test::readLuxColumn(out / "illuminance.csv");
  ASSERT_EQ(resumed.size(), reference.size());
  for (size_t i = 0; i < reference.size(); ++i)
    EXPECT_NEAR(resumed[i], reference[i], 0.01 * reference[i]) << "point " << i;
  nlohmann::json report;
  std::ifstream(out / "report.json") >> report;
  EXPECT_TRUE(report["result"]["resumed_from_checkpoint"].get<bool>());
  EXPECT_LE(report["result"]["unshot_fraction"].get<double>(), 0.001);
}

TEST(Resume, ABakeKilledAtRandomMomentsAndResumedGivesTheUninterruptedAnswer) {
  killAndResume(test::freshTempDir("resume_kill"), {});
}

// Paged: hierarchies evicted between checkpoints are in the store's open transaction, which a
// kill rolls back with the rest, so the resumed bake starts from one consistent checkpoint.
TEST(Resume, APagedBakeKilledAndResumedGivesTheUninterruptedAnswer) {
  const fs::path dir = test::freshTempDir("resume_kill_paged");
  killAndResume(dir, {"--mesh-cache", "64KiB"});
  nlohmann::json whole;
  std::ifstream(dir / "whole/report.json") >> whole;
  EXPECT_GT(whole["memory"]["mesh_cache"]["misses"].get<uint64_t>(), 0u) << "nothing was paged";
}

// Under a budget as well (its cache limit is set before the checkpoint is read).
TEST(Resume, ABakeUnderABudgetKilledAndResumedGivesTheUninterruptedAnswer) {
  killAndResume(test::freshTempDir("resume_kill_budget"), {"--memory-budget", "256MiB", "--mesh-cache", "1KiB"});
}

TEST(Resume, AChangedSceneIsRefused) {
  const fs::path dir = test::freshTempDir("resume_changed");
  const fs::path scene = dir / "box.gltf";
  fs::copy_file(kScene, scene);
  for (const auto& bin : fs::directory_iterator(kScene.parent_path()))
    if (bin.path().extension() == ".bin") fs::copy_file(bin.path(), dir / bin.path().filename());
  const auto result = jobs::runCommand({RADIOSITY_CLI, "bake", scene.string(), "--out", (dir / "out").string(),
                                        "--residual", "0.5"},
                                       std::chrono::seconds(120));
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::ofstream(scene, std::ios::app) << " ";
  const auto resumed = jobs::runCommand({RADIOSITY_CLI, "resume", (dir / "out").string()});
  EXPECT_NE(resumed.exit_code, 0);
  EXPECT_NE(resumed.output.find("the scene has changed since the bake began"), std::string::npos) << resumed.output;
  const auto missing = jobs::runCommand({RADIOSITY_CLI, "resume", dir.string()});
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find("resume.json: missing"), std::string::npos) << missing.output;
}

// A bake that ran to its end, and the same folder resumed after its answer's outputs were
// removed (as when a bake is killed while it writes them).
struct FinishedAndResumed {
  nlohmann::json first, again;  // report.json of the bake, of the resumed bake
  std::vector<double> reference, lux;  // illuminance.csv of each
};

void bakeThenResume(const std::vector<std::string>& bake, const fs::path& out, FinishedAndResumed& r) {
  const auto baked = jobs::runCommand(bake, std::chrono::seconds(300));
  ASSERT_EQ(baked.exit_code, 0) << baked.output;
  r.reference = test::readLuxColumn(out / "illuminance.csv");
  std::ifstream(out / "report.json") >> r.first;
  fs::remove(out / "illuminance.csv");
  fs::remove(out / "report.json");
  const auto resumed = jobs::runCommand({RADIOSITY_CLI, "resume", out.string()}, std::chrono::seconds(300));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  std::ifstream(out / "report.json") >> r.again;
  EXPECT_TRUE(r.again["result"]["resumed_from_checkpoint"].get<bool>());
  r.lux = test::readLuxColumn(out / "illuminance.csv");
  ASSERT_EQ(r.lux.size(), r.reference.size());
}

// Under a budget the mesh's cache limit is set before the checkpoint is read, and evicted the
// scene's fresh root elements; it put them over the refined hierarchies in the store, so a
// finished bake (killed in its outputs, say) resumed to a coarser, darker answer.
TEST(Resume, AFinishedBakeUnderABudgetResumesToItsOwnAnswer) {
  const fs::path dir = test::freshTempDir("resume_budget");
  writePoints(dir / "points.csv");
  FinishedAndResumed r;
  ASSERT_NO_FATAL_FAILURE(bakeThenResume(
      bakeArgs(dir / "out", dir / "points.csv", {"--memory-budget", "256MiB", "--mesh-cache", "1KiB"}), dir / "out", r));
  EXPECT_GT(r.first["memory"]["mesh_cache"]["evictions"].get<uint64_t>(), 0u) << "nothing was paged";
  EXPECT_EQ(r.again["result"]["elements"], r.first["result"]["elements"]);
  for (size_t i = 0; i < r.reference.size(); ++i)
    EXPECT_NEAR(r.lux[i], r.reference[i], 1e-9 * r.reference[i]) << "point " << i;
}

// A spectral bake's channel groups are solved again from the emission: they took the stored
// answer for their own and added it up once per group.
TEST(Resume, AFinishedSpectralBakeResumesToItsOwnAnswer) {
  const fs::path dir = test::freshTempDir("resume_spectral");
  writePoints(dir / "points.csv");
  const fs::path light = fs::path(RADIOSITY_TEST_DATA) / "spectra/cornell_box_light.csv";
  std::vector<std::string> args = bakeArgs(dir / "out", dir / "points.csv",
                                           {"--spectrum", "light:light=" + light.string(), "--spectral", "four_sample"});
  args[std::find(args.begin(), args.end(), "--residual") - args.begin() + 1] = "0.1";
  FinishedAndResumed r;
  ASSERT_NO_FATAL_FAILURE(bakeThenResume(args, dir / "out", r));
  for (size_t i = 0; i < r.reference.size(); ++i)
    EXPECT_NEAR(r.lux[i], r.reference[i], 1e-6 * r.reference[i]) << "point " << i;
}

// The bake goes on in the folder named, where its checkpoint is, not in the --out it was given
// when it began (the folder was moved, or copied to keep the first outputs).
TEST(Resume, AMovedBakeFolderGoesOnWhereItIsNow) {
  const fs::path dir = test::freshTempDir("resume_moved");
  const auto baked = jobs::runCommand({RADIOSITY_CLI, "bake", kScene.string(), "--out", (dir / "first").string(),
                                       "--residual", "0.5", "--checkpoint-interval", "0.1"},
                                      std::chrono::seconds(120));
  ASSERT_EQ(baked.exit_code, 0) << baked.output;
  fs::rename(dir / "first", dir / "moved");
  fs::remove(dir / "moved/report.json");
  const auto resumed = jobs::runCommand({RADIOSITY_CLI, "resume", (dir / "moved").string()}, std::chrono::seconds(120));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_FALSE(fs::exists(dir / "first")) << "resumed into the folder the bake began in";
  nlohmann::json report;
  std::ifstream(dir / "moved/report.json") >> report;
  ASSERT_TRUE(report.contains("result")) << "no report.json in the folder resumed";
  EXPECT_TRUE(report["result"]["resumed_from_checkpoint"].get<bool>());
}

// Killed while it solves its light groups (the all-on solve finished and checkpointed), a bake
// resumes from the all-on mesh and solves every group again: each group's answer, and the all-on
// one, are the uninterrupted bake's.
TEST(Resume, ABakeKilledInItsLightGroupsResumesToTheUninterruptedAnswer) {
  const fs::path dir = test::freshTempDir("resume_light_groups");
  const fs::path scene = scenes::writeClassroomCircuits(dir / "rows.glb", {1.0, 1.0});
  {
    std::ofstream spec(dir / "spec.json");
    spec << nlohmann::json{{"light_groups", {{"A", {scenes::classroomCircuit(0)}}, {"B", {scenes::classroomCircuit(1)}}}}};
    std::ofstream points(dir / "points.csv");
    points << "x,y,z,nx,ny,nz\n";
    for (const auto& p : test::workPlanePoints(scene, 0.8, 5, 5, 0.5))
      points << p.position.x << ',' << p.position.y << ',' << p.position.z << ",0,1,0\n";
  }
  const auto bakeInto = [&](const fs::path& out) {
    return std::vector<std::string>{RADIOSITY_CLI, "bake", scene.string(), "--out", out.string(), "--config",
                                    (dir / "spec.json").string(), "--residual", "0.2", "--checkpoint-interval", "0.1"};
  };
  const auto luxOf = [&](const fs::path& out, const std::string& group) {
    std::vector<std::string> args{RADIOSITY_CLI, "illuminance", out.string(), "--points", (dir / "points.csv").string()};
    if (!group.empty()) args.insert(args.end(), {"--group", group});
    const auto r = jobs::runCommand(args, std::chrono::seconds(120));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const fs::path csv = dir / ("lux_" + out.filename().string() + group + ".csv");
    std::ofstream(csv) << r.output;
    return test::readLuxColumn(csv);
  };
  const auto whole = jobs::runCommand(bakeInto(dir / "whole"), std::chrono::seconds(300));
  ASSERT_EQ(whole.exit_code, 0) << whole.output;

  // Killed once its stderr shows a group's shots under way.
  const fs::path killed = dir / "killed", log = dir / "killed.log";
  {
    jobs::ChildProcess child(bakeInto(killed), fs::current_path(), log);
    bool in_groups = false;
    const auto t0 = Clock::now();
    while (!in_groups && Clock::now() - t0 < std::chrono::seconds(300)) {
      ASSERT_FALSE(child.wait()) << "the bake ended before its light groups were seen";
      std::ifstream in(log);
      std::string line;
      while (std::getline(in, line))
        if (line.starts_with("radiosity: light group") && line.find(" shots 0") == std::string::npos) in_groups = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_TRUE(in_groups);
    child.kill(SIGKILL);
    child.wait(true);
  }
  ASSERT_FALSE(fs::exists(killed / "report.json")) << "killed after its outputs";
  const auto resumed = jobs::runCommand({RADIOSITY_CLI, "resume", killed.string()}, std::chrono::seconds(300));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  nlohmann::json report;
  std::ifstream(killed / "report.json") >> report;
  EXPECT_TRUE(report["result"]["resumed_from_checkpoint"].get<bool>());
  ASSERT_EQ(report["light_groups"].size(), 2u);
  for (const std::string group : {"", "A", "B"}) {
    const std::vector<double> reference = luxOf(dir / "whole", group), lux = luxOf(killed, group);
    ASSERT_EQ(lux.size(), 25u);
    ASSERT_EQ(lux.size(), reference.size());
    for (size_t i = 0; i < lux.size(); ++i)
      EXPECT_NEAR(lux[i], reference[i], 1e-6 * reference[i]) << "group '" << group << "', point " << i;
  }
}

}  // namespace
}  // namespace rad
