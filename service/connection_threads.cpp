#include "service/connection_threads.h"

#include <system_error>

namespace rad::service {

void ConnectionThreads::enqueue(std::function<void()> fn) {
  std::unique_lock lock(mutex_);
  joinFinished();
  auto done = std::make_shared<std::atomic<bool>>(false);
  auto task = std::make_shared<std::function<void()>>(std::move(fn));
  try {
    workers_.push_back({std::thread([task, done] {
                          (*task)();
                          *task = nullptr;
                          *done = true;
                        }),
                        done});
  } catch (const std::system_error&) {
    // No thread to be had (the system's limit): the connection is served here, on the accept
    // thread, rather than leaked; it only owns its socket through the task.
    lock.unlock();
    (*task)();
  }
}

void ConnectionThreads::shutdown() {
  std::list<Worker> workers;
  {
    std::lock_guard lock(mutex_);
    workers.swap(workers_);
  }
  for (Worker& w : workers)
    if (w.thread.joinable()) w.thread.join();
}

void ConnectionThreads::joinFinished() {
  for (auto it = workers_.begin(); it != workers_.end();) {
    if (*it->done) {
      it->thread.join();
      it = workers_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace rad::service
