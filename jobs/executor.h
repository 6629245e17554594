#pragma once
// Executors take queued jobs from the JobQueue and run each bake as `radiosity bake` (the same
// command a user runs) in the job's own folder. The local executor is a pool of workers, each
// running one bake as a child process: that keeps a bad scene's crash, leak or runaway memory
// away from the server; the worker enforces the job's wall-time and memory limits, reads its
// progress file into the database, and acts on cancel requests. Children die with the server
// (PR_SET_PDEATHSIG), and a restarted server queues the interrupted jobs again. The Slurm
// executor (slurm_executor.h) hands the same command to sbatch instead.
#include "jobs/job_queue.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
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

struct ExecutorConfig {
  std::filesystem::path data_dir;
  std::filesystem::path bake_program;  // the radiosity executable
  int workers = 1;                     // local: bakes at once
  JobLimits limits;                    // the server's: defaults and ceilings of the jobs' own
  int max_attempts = 3;                // local: interrupted by server stops before a job fails
  size_t max_running_per_client = 0;   // a client's jobs running at once; 0: any number
  std::chrono::milliseconds poll{100};
};

// The command line that bakes `job` (argv, without a shell: no user text is ever parsed by one).
std::vector<std::string> bakeCommand(const ExecutorConfig& config, const JobRecord& job);
// The job's limits: the smaller of its spec's and the server's, the server's where it sets none.
JobLimits effectiveLimits(const ExecutorConfig& config, const JobRecord& job);
// The job's progress file with the executor's own fields, or nothing before the bake wrote one.
std::optional<nlohmann::json> readProgressFile(const std::filesystem::path& file);

// The one-line reason a finished bake gives in its log: the last "radiosity: ..." line, without
// the server's paths (withoutServerPaths).
std::string failureMessageFromLog(const JobFolder& folder);
// `message` with the job folder's paths made relative to its input (where the client's own
// names are) and any other path of the server's data folder shortened to "DATA/": clients see
// messages, and the server's layout is not theirs to know.
std::string withoutServerPaths(std::string message, const JobFolder& folder);

struct ExecutorStatus {
  std::string name;    // "local", "slurm"
  size_t running = 0;  // bakes running now
  size_t waiting = 0;  // handed to the scheduler and waiting there
};

class Executor {
 public:
  virtual ~Executor() = default;
  // Picks up what a previous server left, then starts taking jobs.
  virtual void start() = 0;
  // A job was queued.
  virtual void notify() = 0;
  virtual void stop() = 0;
  virtual ExecutorStatus status() const = 0;
};

}  // namespace rad::jobs
