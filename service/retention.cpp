#include "service/retention.h"

#include "jobs/executor.h"
#include "jobs/log.h"

#include <algorithm>
#include <chrono>

namespace rad::service {

namespace fs = std::filesystem;

bool purgeJob(jobs::JobQueue& queue, const fs::path& data_dir, std::string_view id) {
  // The record first: once it is gone nobody finds the job, and its folder can go.
  if (!jobs::isJobId(id) || !queue.remove(id)) return false;
  std::error_code ec;
  fs::remove_all(jobs::jobFolder(data_dir, id).root, ec);
  jobs::logEvent("job_purged", {{"job", std::string(id)}});
  return true;
}

uint64_t jobsDiskBytes(const fs::path& data_dir, std::string_view id) {
  uint64_t bytes = 0;
  std::error_code ec;
  const fs::path root = id.empty() ? data_dir / "jobs" : jobs::jobFolder(data_dir, id).root;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    std::error_code size_ec;
    if (it->is_regular_file(size_ec) && !it->is_symlink(size_ec)) bytes += it->file_size(size_ec);
  }
  return bytes;
}

RetentionSweeper::RetentionSweeper(jobs::JobQueue& queue, fs::path data_dir, double retention_s)
    : queue_(queue), data_dir_(std::move(data_dir)), retention_s_(retention_s), thread_([this] { run(); }) {}

RetentionSweeper::~RetentionSweeper() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void RetentionSweeper::run() {
  // A sweep a quarter of the retention time apart (at most a minute): a job outlives its time
  // by at most that.
  const auto every = std::chrono::duration<double>(std::clamp(retention_s_ / 4, 0.25, 60.0));
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    lock.unlock();
    sweep();
    lock.lock();
    wake_.wait_for(lock, every, [this] { return stopping_; });
  }
}

void RetentionSweeper::sweep() {
  const auto now = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::system_clock::now().time_since_epoch());
  try {
    for (const auto& id : queue_.endedBefore(now.count() - static_cast<int64_t>(retention_s_ * 1000)))
      purgeJob(queue_, data_dir_, id);
  } catch (const std::exception& e) {  // a busy database: the next sweep tries again
    jobs::logEvent("retention_failed", {{"message", e.what()}}, jobs::LogLevel::warning);
  }
}

}  // namespace rad::service
