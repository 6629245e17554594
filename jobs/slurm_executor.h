#pragma once
// The Slurm executor: each job becomes one `sbatch` job that runs `radiosity bake` on a compute
// node against the job's folder, which must be on a filesystem the nodes share. State comes from
// squeue, then scontrol (or sacct where accounting runs) once the job has left the queue:
//   PENDING, CONFIGURING, REQUEUED, REQUEUE_HOLD, SUSPENDED, PREEMPTED → queued (alive)
//   RUNNING, COMPLETING                                                → running
//   COMPLETED                                                          → succeeded
//   FAILED, TIMEOUT, OUT_OF_MEMORY, NODE_FAIL, BOOT_FAIL, DEADLINE     → failed, with the state
//   CANCELLED                                    → cancelled if we asked, failed otherwise
// A preempted or requeued job is started again by Slurm itself (`--requeue`); the bake then starts
// over (it resumes from its store once the out-of-core store lands). Cancel is `scancel`. The
// spec's limits become `--mem` and `--time`. Every command is an argv vector: no shell ever sees
// a user's text. A restarted server finds its Slurm jobs by the ids in the database.
#include "jobs/executor.h"

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace rad::jobs {

struct SlurmConfig {
  std::string partition;                   // empty: the cluster's default
  std::vector<std::string> extra_sbatch;   // operator's own sbatch options (from the command line)
  std::chrono::milliseconds poll{1000};
};

// The job's state as Slurm names it, mapped onto ours.
struct SlurmState {
  std::string name;  // e.g. "PENDING"; empty when Slurm no longer knows the job
  std::string reason;
};
enum class SlurmPhase { waiting, running, succeeded, failed, cancelled, unknown };
SlurmPhase slurmPhase(std::string_view state);

// sbatch's argv for a job (exposed for tests): the wrapper script, then bakeCommand().
std::vector<std::string> sbatchCommand(const ExecutorConfig& config, const SlurmConfig& slurm,
                                       const JobRecord& job, const std::filesystem::path& wrapper);

class SlurmExecutor final : public Executor {
 public:
  SlurmExecutor(JobQueue& queue, ExecutorConfig config, SlurmConfig slurm);
  ~SlurmExecutor() override;
  SlurmExecutor(const SlurmExecutor&) = delete;
  SlurmExecutor& operator=(const SlurmExecutor&) = delete;

  void start() override;
  void notify() override;
  void stop() override;
  ExecutorStatus status() const override;

 private:
  void loop();
  void submitQueued();
  void track(const JobRecord& job);
  void finish(const JobRecord& job, JobState state, const std::string& message);
  SlurmState stateOf(const std::string& slurm_id) const;
  std::string failureMessage(const JobRecord& job, const SlurmState& state) const;

  JobQueue& queue_;
  ExecutorConfig config_;
  SlurmConfig slurm_;
  std::filesystem::path wrapper_;
  std::thread thread_;
  std::atomic<bool> stopping_{false};
  std::atomic<size_t> running_{0};
  std::atomic<size_t> waiting_{0};
  std::mutex wake_mutex_;
  std::condition_variable wake_;
};

}  // namespace rad::jobs
