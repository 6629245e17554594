// The Slurm executor's pure parts: the state mapping and the sbatch command line. (The cluster
// itself is exercised end to end by tests/slurm/slurm_executor_test.sh.)
#include "jobs/slurm_executor.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace rad::jobs {
namespace {

TEST(SlurmExecutor, MapsEverySlurmStateOntoOurs) {
  for (const auto* s : {"PENDING", "CONFIGURING", "REQUEUED", "REQUEUE_HOLD", "SUSPENDED", "PREEMPTED"})
    EXPECT_EQ(slurmPhase(s), SlurmPhase::waiting) << s;
  for (const auto* s : {"RUNNING", "COMPLETING"}) EXPECT_EQ(slurmPhase(s), SlurmPhase::running) << s;
  EXPECT_EQ(slurmPhase("COMPLETED"), SlurmPhase::succeeded);
  for (const auto* s : {"FAILED", "TIMEOUT", "OUT_OF_MEMORY", "NODE_FAIL", "BOOT_FAIL", "DEADLINE"})
    EXPECT_EQ(slurmPhase(s), SlurmPhase::failed) << s;
  EXPECT_EQ(slurmPhase("CANCELLED"), SlurmPhase::cancelled);
  EXPECT_EQ(slurmPhase("SOMETHING_NEW"), SlurmPhase::unknown);
}

TEST(SlurmExecutor, LimitsBecomeMemAndTimeAndTheBakeIsPassedAsArguments) {
  ExecutorConfig config;
  config.data_dir = "/shared/radiosity";
  config.bake_program = "/usr/local/bin/radiosity";
  SlurmConfig slurm;
  slurm.partition = "bake";
  JobRecord job;
  job.id = newJobId();
  job.scene = "my scene; rm -rf ~.gltf";  // hostile text stays one argv element
  job.limits = {90.0, 40ull * 1048576};
  const auto argv = sbatchCommand(config, slurm, job, "/shared/radiosity/slurm-job.sh");
  const auto has = [&](const std::string& a) { return std::find(argv.begin(), argv.end(), a) != argv.end(); };
  EXPECT_EQ(argv.front(), "sbatch");
  EXPECT_TRUE(has("--mem=40M"));
  EXPECT_TRUE(has("--time=2")) << "90 s rounds up to 2 minutes";
  EXPECT_TRUE(has("--partition=bake"));
  EXPECT_TRUE(has("--requeue"));
  EXPECT_TRUE(has("/shared/radiosity/jobs/" + job.id + "/input/my scene; rm -rf ~.gltf"));
  const auto wrapper = std::find(argv.begin(), argv.end(), "/shared/radiosity/slurm-job.sh");
  ASSERT_NE(wrapper, argv.end());
  EXPECT_EQ(*(wrapper + 1), "/usr/local/bin/radiosity");
  EXPECT_EQ(*(wrapper + 2), "bake");
}

TEST(SlurmExecutor, TheServersLimitsAreCeilingsOfTheSpecs) {
  ExecutorConfig config;
  config.data_dir = "/d";
  config.bake_program = "/r";
  config.limits = {180.0, 24ull * 1048576};
  JobRecord job;
  job.id = newJobId();
  job.scene = "s.glb";
  job.limits = {1e9, 1ull << 50};  // a spec asking for more than the operator allows
  auto argv = sbatchCommand(config, {}, job, "/d/w.sh");
  const auto has = [&](const std::string& a) { return std::find(argv.begin(), argv.end(), a) != argv.end(); };
  EXPECT_TRUE(has("--mem=24M"));
  EXPECT_TRUE(has("--time=3"));
  job.limits = {60.0, 8ull * 1048576};  // less than the server's: the spec's stand
  argv = sbatchCommand(config, {}, job, "/d/w.sh");
  EXPECT_TRUE(has("--mem=8M"));
  EXPECT_TRUE(has("--time=1"));
  job.limits = {};  // none: the server's
  EXPECT_EQ(effectiveLimits(config, job).memory_bytes, 24ull * 1048576);
  EXPECT_EQ(effectiveLimits(config, job).wall_s, 180.0);
}

TEST(SlurmExecutor, NoLimitsNoMemOrTime) {
  ExecutorConfig config;
  config.data_dir = "/d";
  config.bake_program = "/r";
  JobRecord job;
  job.id = newJobId();
  job.scene = "s.glb";
  for (const auto& a : sbatchCommand(config, {}, job, "/d/w.sh")) {
    EXPECT_FALSE(a.starts_with("--mem")) << a;
    EXPECT_FALSE(a.starts_with("--time")) << a;
  }
}

}  // namespace
}  // namespace rad::jobs
