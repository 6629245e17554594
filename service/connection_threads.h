#pragma once
// cpp-httplib's task queue as one thread per connection: its default is a pool of eight, which
// eight slow clients fill. The connection limiter bounds how many there are; every thread is
// joined, those that ended at the next connection and the rest at shutdown.
#include <httplib.h>

#include <atomic>
#include <list>
#include <memory>
#include <mutex>
#include <thread>

namespace rad::service {

class ConnectionThreads : public httplib::TaskQueue {
 public:
  ConnectionThreads() = default;
  ~ConnectionThreads() override { shutdown(); }
  ConnectionThreads(const ConnectionThreads&) = delete;
  ConnectionThreads& operator=(const ConnectionThreads&) = delete;

  void enqueue(std::function<void()> fn) override;
  void shutdown() override;

 private:
  struct Worker {
    std::thread thread;
    std::shared_ptr<std::atomic<bool>> done;
  };
  void joinFinished();
  std::mutex mutex_;
  std::list<Worker> workers_;
};

}  // namespace rad::service
