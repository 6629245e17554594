#pragma once
// The job queue: one SQLite database (WAL) in the service's data folder. Every state change is
// one transaction, so a server killed at any moment leaves each job in exactly one state, and a
// restart finds the jobs that were running and queues them again.
#include "jobs/job_id.h"
#include "storage/sqlite.h"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>


namespace rad::jobs {

enum class JobState { queued, running, succeeded, failed, cancelled };

std::string_view stateName(JobState state);
std::optional<JobState> stateFromName(std::string_view name);
bool isFinal(JobState state);
inline constexpr std::array kAllStates{JobState::queued, JobState::running, JobState::succeeded,
                                JobState::failed, JobState::cancelled};

struct JobLimits {
  double wall_s = 0.0;         // 0: none
  uint64_t memory_bytes = 0;   // peak resident memory of the bake; 0: none
};

struct NewJob {
  std::string id;               // from newJobId(); its folder already holds the upload
  std::string scene;            // file name of the scene inside the job's input folder
  std::string idempotency_key;  // empty: none; else unique among the client's jobs
  JobLimits limits;
  std::string client;           // who submitted it (clients file); empty without one
};

struct JobRecord {
  std::string id;
  JobState state = JobState::queued;
  std::string scene;
  int attempts = 0;             // times a worker started it
  bool cancel_requested = false;
  std::string message;          // why it failed or was cancelled, or a note on a restart
  int64_t created_ms = 0;       // Unix time in milliseconds
  int64_t started_ms = 0;       // 0 until a worker starts it
  int64_t finished_ms = 0;      // 0 until it ends
  JobLimits limits;
  nlohmann::json progress = nlohmann::json::object();
  // The job's id in an external scheduler (a Slurm job id) once it was handed over; empty for
  // the local executor. A job with one stays alive across server restarts.
  std::string executor_ref;
  std::string client;
};

struct CreatedJob {
  JobRecord job;
  bool created = true;  // false: an earlier job with the same idempotency key
};

class JobQueue {
 public:
  // Opens (creating if needed) the database. Throws std::runtime_error naming the file when it
  // is not a job database of this version.
  explicit JobQueue(const std::filesystem::path& database);
  ~JobQueue();
  JobQueue(const JobQueue&) = delete;
  JobQueue& operator=(const JobQueue&) = delete;

  // Registers a queued job, or returns the job an earlier call made with the same idempotency
  // key (and registers nothing).
  CreatedJob create(const NewJob& job);
  std::optional<JobRecord> get(std::string_view id) const;
  // The client's job created with this idempotency key.
  std::optional<JobRecord> byIdempotencyKey(std::string_view client, std::string_view key) const;
  // Jobs in creation order, `limit` of them, starting after the job `after` (empty: the first).
  // With `client`, only that client's.
  std::vector<JobRecord> list(size_t limit, std::string_view after = {},
                              const std::optional<std::string>& client = std::nullopt) const;
  // The client's jobs that are queued or running, and all its jobs' ids.
  size_t activeJobsOf(std::string_view client) const;
  std::vector<std::string> jobsOf(std::string_view client) const;
  std::map<std::pair<std::string, JobState>, size_t> countByClientAndState() const;
  std::map<JobState, size_t> countByState() const;
  // Durations (seconds) of the bakes that ended in success, for the metrics.
  std::vector<double> finishedDurations() const;

  // The oldest queued job not yet handed to a scheduler, with one more attempt, now in state
  // `as`: running for the local executor; queued for an external scheduler, which says when the
  // job runs (the caller must be the only one claiming for it). Nothing when the queue is empty.
  // With `max_running_per_client`, a job whose client has that many running waits its turn.
  std::optional<JobRecord> claimNext(JobState as = JobState::running, size_t max_running_per_client = 0);
  // For an external scheduler: records its id for the job, and whether the job waits there
  // (state queued) or runs (running).
  void setExecutorRef(std::string_view id, std::string_view ref);
  void setWaiting(std::string_view id, bool waiting);
  // Jobs handed to an external scheduler that have not ended.
  std::vector<JobRecord> withExecutorRef() const;
  void setProgress(std::string_view id, const nlohmann::json& progress);
  // Forgets a job that has ended; false when it has not ended (or there is none).
  bool remove(std::string_view id);
  // Jobs that ended before `ms` (Unix milliseconds).
  std::vector<std::string> endedBefore(int64_t ms) const;
  // Ends a running job. A job already final stays as it is (a cancel won the race).
  void finish(std::string_view id, JobState state, std::string_view message);
  // Cancels a queued job at once; a running one (or one waiting in an external scheduler) gets
  // cancel_requested for its executor to act on.
  // Returns the job after the change, nothing for an unknown id.
  std::optional<JobRecord> cancel(std::string_view id);
  // After a restart: running jobs of the local executor go back to the queue (or fail after
  // `max_attempts`); jobs with an executor_ref are left to their scheduler. Returns the ids
  // requeued.
  std::vector<std::string> requeueInterrupted(int max_attempts);

 private:
  std::optional<JobRecord> getLocked(std::string_view id) const;
  void execute(const char* sql) const;

  std::filesystem::path path_;
  storage::SqliteHandle db_;
  mutable std::mutex mutex_;
};

nlohmann::json toJson(const JobRecord& job);

}  // namespace rad::jobs
