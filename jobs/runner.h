#pragma once
// The local executor: a pool of workers that take queued jobs from the JobQueue and run each bake
// as a child process (`radiosity bake`, the same command a user runs), in the job's own folder.
// A child process keeps a bad scene's crash, leak or runaway memory away from the server; the
// worker enforces the job's wall-time and memory limits, reads its progress file into the
// database, and acts on cancel requests. Children die with the server (PR_SET_PDEATHSIG), and a
// restarted server queues the interrupted jobs again.
#include "jobs/job_queue.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace rad::jobs {

// Where a job's files live: DATA/jobs/<id>/{input/, out/, progress.json, bake.log}.
struct JobFolder {
  std::filesystem::path root;
  std::filesystem::path input() const { return root / "input"; }
  std::filesystem::path out() const { return root / "out"; }
  std::filesystem::path progress() const { return root / "progress.json"; }
  std::filesystem::path log() const { return root / "bake.log"; }
  // The uploaded job spec; a name no upload can take (uploaded names never start with '.').
  std::filesystem::path spec() const { return input() / ".spec.json"; }
};
JobFolder jobFolder(const std::filesystem::path& data_dir, std::string_view id);

struct RunnerConfig {
  std::filesystem::path data_dir;
  std::filesystem::path bake_program;  // the radiosity executable
  int workers = 1;
  JobLimits default_limits;            // for jobs that set none
  int max_attempts = 3;                // interrupted by server stops before a job fails
  std::chrono::milliseconds poll{100};
};

// The command line a worker runs for `job` (argv, without a shell: no user text is ever parsed
// by one). Exposed for the Slurm executor and for tests.
std::vector<std::string> bakeCommand(const RunnerConfig& config, const JobRecord& job);

// The one-line reason a finished bake gives in its log: the last "radiosity: ..." line.
std::string failureMessageFromLog(const std::filesystem::path& log);

class Runner {
 public:
  Runner(JobQueue& queue, RunnerConfig config);
  ~Runner();  // stop()
  Runner(const Runner&) = delete;
  Runner& operator=(const Runner&) = delete;

  // Requeues what a previous server left running, then starts the workers.
  void start();
  // Wakes an idle worker (a job was queued).
  void notify();
  // Kills running bakes and joins the workers; their jobs stay running in the database and are
  // queued again by the next start().
  void stop();
  size_t busyWorkers() const { return busy_.load(); }
  const RunnerConfig& config() const { return config_; }

 private:
  void work();
  void runJob(const JobRecord& job);

  JobQueue& queue_;
  RunnerConfig config_;
  std::vector<std::thread> workers_;
  std::atomic<bool> stopping_{false};
  std::atomic<size_t> busy_{0};
  std::mutex wake_mutex_;
  std::condition_variable wake_;
};

}  // namespace rad::jobs
