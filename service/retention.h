#pragma once
// Ended jobs' data removed: on request (DELETE /v1/jobs/{id}?purge=true), and by itself after
// the operator's retention time (--retention).
#include "jobs/job_queue.h"

#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <string_view>
#include <thread>

namespace rad::service {

// Forgets an ended job and removes its folder; false when the job has not ended (or is unknown).
bool purgeJob(jobs::JobQueue& queue, const std::filesystem::path& data_dir, std::string_view id);

// Bytes the job folders take (DATA/jobs), or one job's folder, for /metrics and the disk quota.
uint64_t jobsDiskBytes(const std::filesystem::path& data_dir, std::string_view id = {});

// A thread that purges the jobs that ended more than `retention_s` ago, now and then.
class RetentionSweeper {
 public:
  RetentionSweeper(jobs::JobQueue& queue, std::filesystem::path data_dir, double retention_s);
  ~RetentionSweeper();
  RetentionSweeper(const RetentionSweeper&) = delete;
  RetentionSweeper& operator=(const RetentionSweeper&) = delete;

 private:
  void run();
  void sweep();
  jobs::JobQueue& queue_;
  std::filesystem::path data_dir_;
  double retention_s_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace rad::service
