// The job database: states, attempts, idempotency, cancel and restart recovery, on a real
// SQLite file on disk.
#include "jobs/job_queue.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <fstream>

namespace rad::jobs {
namespace {

namespace fs = std::filesystem;

NewJob newJob(std::string key = {}, std::string client = {}) {
  return {newJobId(), "scene.gltf", std::move(key), {}, std::move(client)};
}

TEST(JobQueue, JobsRunInSubmissionOrderAndCountAttempts) {
  const fs::path dir = test::freshTempDir("job_queue_order");
  JobQueue queue(dir / "jobs.sqlite");
  const auto a = queue.create(newJob()).job;
  const auto b = queue.create(newJob()).job;
  EXPECT_EQ(a.state, JobState::queued);
  const auto first = queue.claimNext();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->id, a.id);
  EXPECT_EQ(first->state, JobState::running);
  EXPECT_EQ(first->attempts, 1);
  EXPECT_GT(first->started_ms, 0);
  EXPECT_EQ(queue.claimNext()->id, b.id);
  EXPECT_FALSE(queue.claimNext());
  queue.finish(a.id, JobState::succeeded, "");
  EXPECT_EQ(queue.get(a.id)->state, JobState::succeeded);
  // A final job stays final.
  queue.finish(a.id, JobState::failed, "late");
  EXPECT_EQ(queue.get(a.id)->state, JobState::succeeded);
  const auto counts = queue.countByState();
  EXPECT_EQ(counts.at(JobState::succeeded), 1u);
  EXPECT_EQ(counts.at(JobState::running), 1u);
  EXPECT_EQ(counts.at(JobState::queued), 0u);
}

TEST(JobQueue, SameIdempotencyKeyGivesTheSameJob) {
  const fs::path dir = test::freshTempDir("job_queue_idempotency");
  JobQueue queue(dir / "jobs.sqlite");
  const auto first = queue.create(newJob("key-1"));
  const auto again = queue.create(newJob("key-1"));
  const auto other = queue.create(newJob("key-2"));
  EXPECT_TRUE(first.created);
  EXPECT_FALSE(again.created);
  EXPECT_EQ(again.job.id, first.job.id);
  EXPECT_NE(other.job.id, first.job.id);
  EXPECT_EQ(queue.list(100).size(), 2u);
}

TEST(JobQueue, JobsAndKeysBelongToTheirClient) {
  const fs::path dir = test::freshTempDir("job_queue_clients");
  JobQueue queue(dir / "jobs.sqlite");
  const auto alice = queue.create(newJob("key-1", "alice"));
  const auto bob = queue.create(newJob("key-1", "bob"));
  EXPECT_TRUE(bob.created) << "the same key from another client is another job";
  EXPECT_NE(alice.job.id, bob.job.id);
  EXPECT_EQ(queue.create(newJob("key-1", "bob")).job.id, bob.job.id);
  EXPECT_EQ(queue.get(bob.job.id)->client, "bob");
  ASSERT_EQ(queue.list(10, {}, std::string("alice")).size(), 1u);
  EXPECT_EQ(queue.list(10, {}, std::string("alice"))[0].id, alice.job.id);
  EXPECT_EQ(queue.list(10).size(), 2u);
  EXPECT_EQ(queue.activeJobsOf("alice"), 1u);
  queue.cancel(alice.job.id);
  EXPECT_EQ(queue.activeJobsOf("alice"), 0u);
  EXPECT_EQ(queue.jobsOf("bob"), std::vector<std::string>{bob.job.id});
  EXPECT_TRUE(queue.remove(alice.job.id)) << "an ended job can be removed";
  EXPECT_FALSE(queue.remove(bob.job.id)) << "a queued one cannot";
  EXPECT_FALSE(queue.get(alice.job.id));
}

TEST(JobQueue, AClientAtItsRunningQuotaWaitsItsTurn) {
  const fs::path dir = test::freshTempDir("job_queue_running_quota");
  JobQueue queue(dir / "jobs.sqlite");
  const auto alice1 = queue.create(newJob({}, "alice")).job.id;
  const auto alice2 = queue.create(newJob({}, "alice")).job.id;
  const auto bob = queue.create(newJob({}, "bob")).job.id;
  EXPECT_EQ(queue.claimNext(JobState::running, 1)->id, alice1);
  EXPECT_EQ(queue.claimNext(JobState::running, 1)->id, bob) << "alice's second job must wait for her first";
  EXPECT_FALSE(queue.claimNext(JobState::running, 1));
  queue.finish(alice1, JobState::succeeded, "");
  EXPECT_EQ(queue.claimNext(JobState::running, 1)->id, alice2);
}

TEST(JobQueue, AVersion1DatabaseGainsTheClientColumn) {
  const fs::path dir = test::freshTempDir("job_queue_migration");
  const fs::path file = dir / "jobs.sqlite";
  std::string id;
  {
    JobQueue queue(file);
    id = queue.create(newJob()).job.id;
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  // What version 1 was: the same table without the client column.
  ASSERT_EQ(sqlite3_exec(db, "ALTER TABLE jobs DROP COLUMN client; PRAGMA user_version=1", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  JobQueue queue(file);
  ASSERT_TRUE(queue.get(id));
  EXPECT_EQ(queue.get(id)->client, "");
  EXPECT_TRUE(queue.create(newJob("k", "alice")).created);
}

TEST(JobQueue, CancelEndsAQueuedJobAndFlagsARunningOne) {
  const fs::path dir = test::freshTempDir("job_queue_cancel");
  JobQueue queue(dir / "jobs.sqlite");
  const auto running = queue.create(newJob()).job;
  const auto waiting = queue.create(newJob()).job;
  queue.claimNext();
  EXPECT_EQ(queue.cancel(waiting.id)->state, JobState::cancelled);
  const auto flagged = queue.cancel(running.id);
  EXPECT_EQ(flagged->state, JobState::running);
  EXPECT_TRUE(flagged->cancel_requested);
  EXPECT_FALSE(queue.cancel(newJobId()));
  EXPECT_FALSE(queue.claimNext()) << "a cancelled job must not run";
}

TEST(JobQueue, ListPagesThroughJobsInOrder) {
  const fs::path dir = test::freshTempDir("job_queue_pages");
  JobQueue queue(dir / "jobs.sqlite");
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(queue.create(newJob()).job.id);
  std::vector<std::string> seen;
  std::string after;
  for (int page = 0; page < 10; ++page) {
    const auto jobs = queue.list(2, after);
    if (jobs.empty()) break;
    for (const auto& job : jobs) seen.push_back(job.id);
    after = jobs.back().id;
  }
  EXPECT_EQ(seen, ids);
}

TEST(JobQueue, ARestartRequeuesRunningJobsUntilTheirAttemptsRunOut) {
  const fs::path dir = test::freshTempDir("job_queue_restart");
  std::string id, cancelling;
  {
    JobQueue queue(dir / "jobs.sqlite");
    id = queue.create(newJob()).job.id;
    cancelling = queue.create(newJob()).job.id;
    queue.claimNext();
    queue.claimNext();
    queue.cancel(cancelling);
    queue.setProgress(id, {{"phase", "solve"}});
  }  // the server "dies" with both running
  JobQueue queue(dir / "jobs.sqlite");
  EXPECT_EQ(queue.get(id)->progress.value("phase", ""), "solve") << "progress survives the restart";
  EXPECT_EQ(queue.requeueInterrupted(2), std::vector<std::string>{id});
  EXPECT_EQ(queue.get(id)->state, JobState::queued);
  EXPECT_NE(queue.get(id)->message.find("restarted"), std::string::npos);
  EXPECT_EQ(queue.get(cancelling)->state, JobState::cancelled);
  EXPECT_EQ(queue.claimNext()->attempts, 2);
  EXPECT_TRUE(queue.requeueInterrupted(2).empty());
  EXPECT_EQ(queue.get(id)->state, JobState::failed) << "a job that kills its server every time must stop";
}

TEST(JobQueue, JobsHandedToASchedulerStayWithItAcrossRestarts) {
  const fs::path dir = test::freshTempDir("job_queue_scheduler");
  std::string id;
  {
    JobQueue queue(dir / "jobs.sqlite");
    id = queue.create(newJob()).job.id;
    const auto claimed = queue.claimNext(JobState::queued);  // as the Slurm executor claims
    ASSERT_TRUE(claimed);
    EXPECT_EQ(claimed->state, JobState::queued) << "not running before the scheduler runs it";
    EXPECT_EQ(claimed->attempts, 1);
    queue.setExecutorRef(id, "4711");
    queue.setWaiting(id, true);  // PENDING in Slurm
    EXPECT_EQ(queue.get(id)->state, JobState::queued);
    EXPECT_FALSE(queue.claimNext()) << "a job waiting in the scheduler must not be submitted twice";
  }
  JobQueue queue(dir / "jobs.sqlite");
  EXPECT_TRUE(queue.requeueInterrupted(1).empty());
  ASSERT_EQ(queue.withExecutorRef().size(), 1u);
  EXPECT_EQ(queue.withExecutorRef()[0].executor_ref, "4711");
  const auto cancelled = queue.cancel(id);
  EXPECT_EQ(cancelled->state, JobState::queued) << "the scheduler's job must be cancelled first";
  EXPECT_TRUE(cancelled->cancel_requested);
  queue.finish(id, JobState::cancelled, "scancel");
  EXPECT_EQ(queue.get(id)->state, JobState::cancelled);
  EXPECT_TRUE(queue.withExecutorRef().empty());
}

TEST(JobQueue, RefusesADatabaseOfAnotherVersion) {
  const fs::path dir = test::freshTempDir("job_queue_version");
  const fs::path file = dir / "jobs.sqlite";
  { JobQueue queue(file); }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "PRAGMA user_version=99", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  try {
    JobQueue queue(file);
    FAIL() << "opened a version-99 database";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("version 99"), std::string::npos) << e.what();
  }
}

TEST(JobQueue, RefusesAFileThatIsNotADatabase) {
  const fs::path dir = test::freshTempDir("job_queue_foreign");
  const fs::path file = dir / "jobs.sqlite";
  std::ofstream(file) << "this is not an SQLite database, but it is long enough to have a header";
  EXPECT_THROW(JobQueue queue(file), std::runtime_error);
}

TEST(JobQueue, IdsAreHexAndDistinct) {
  const std::string a = newJobId();
  EXPECT_TRUE(isJobId(a));
  EXPECT_NE(a, newJobId());
  EXPECT_FALSE(isJobId("../../etc/passwd"));
  EXPECT_FALSE(isJobId(a.substr(1)));
}

}  // namespace
}  // namespace rad::jobs
