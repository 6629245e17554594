#pragma once
// The local executor: a pool of workers, each running one bake as a child process.
#include "jobs/executor.h"

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace rad::jobs {

class LocalExecutor final : public Executor {
 public:
  LocalExecutor(JobQueue& queue, ExecutorConfig config);
  ~LocalExecutor() override;  // stop()
  LocalExecutor(const LocalExecutor&) = delete;
  LocalExecutor& operator=(const LocalExecutor&) = delete;

  // Requeues what a previous server left running, then starts the workers.
  void start() override;
  // Wakes an idle worker.
  void notify() override;
  // Kills running bakes and joins the workers; their jobs stay running in the database and are
  // queued again by the next start().
  void stop() override;
  ExecutorStatus status() const override { return {"local", busy_.load(), 0}; }

 private:
  void work();
  void runJob(const JobRecord& job);

  JobQueue& queue_;
  ExecutorConfig config_;
  std::vector<std::thread> workers_;
  std::atomic<bool> stopping_{false};
  std::atomic<size_t> busy_{0};
  std::mutex wake_mutex_;
  std::condition_variable wake_;
};

}  // namespace rad::jobs
