#include "jobs/local_executor.h"

#include "jobs/log.h"
#include "jobs/process.h"
#include "jobs/progress.h"

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstring>
#include <thread>
#include <fstream>
#include <optional>
#include <sstream>
#include <system_error>

namespace rad::jobs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string mib(uint64_t bytes) {
  std::ostringstream out;
  out.precision(1);
  out << std::fixed << static_cast<double>(bytes) / 1048576.0 << " MiB";
  return out.str();
}

// The kernel's limit on a bake's writable private memory, above its resident limit: Embree and
// TBB reserve address space they do not touch (a Cornell bake resident at 33 MiB cannot create
// its Embree device under 128 MiB of RLIMIT_DATA, and runs under 192 MiB), and every thread has
// an 8 MiB stack. The resident limit itself is the worker's, polled; this is the backstop against
// an allocation too fast for the poll.
uint64_t kernelDataLimit(uint64_t resident_limit) {
#ifdef __SANITIZE_ADDRESS__
  // AddressSanitizer's shadow is terabytes of writable address space, which RLIMIT_DATA counts:
  // a sanitizer build of the bake could not start under any limit, so only the poll holds there.
  (void)resident_limit;
  return 0;
#endif
  if (resident_limit == 0) return 0;
  constexpr uint64_t kReserve = 256ull << 20;
  constexpr uint64_t kPerThread = 16ull << 20;
  return resident_limit + kReserve + kPerThread * std::max(1u, std::thread::hardware_concurrency());
}

struct Outcome {
  JobState state;
  std::string message;
};

Outcome outcomeOfExit(int status, const JobFolder& folder, const JobLimits& limits) {
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {JobState::succeeded, ""};
  std::string reason = failureMessageFromLog(folder);
  if (limits.memory_bytes > 0 && reason == "out of memory")
    return {JobState::failed, "exceeded its memory limit of " + mib(limits.memory_bytes) +
                                  " (the kernel refused an allocation: " + mib(kernelDataLimit(limits.memory_bytes)) +
                                  " of data, RLIMIT_DATA)"};
  if (WIFSIGNALED(status)) {
    const std::string signal = "the bake was killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
                               strsignal(WTERMSIG(status)) + ")";
    return {JobState::failed, reason.empty() ? signal : signal + ": " + reason};
  }
  if (reason.empty()) reason = "the bake exited with status " + std::to_string(WEXITSTATUS(status));
  return {JobState::failed, reason};
}

}  // namespace

LocalExecutor::LocalExecutor(JobQueue& queue, ExecutorConfig config) : queue_(queue), config_(std::move(config)) {}

LocalExecutor::~LocalExecutor() { stop(); }

void LocalExecutor::start() {
  for (const auto& id : queue_.requeueInterrupted(config_.max_attempts))
    logEvent("job_requeued", {{"job", id}, {"reason", "interrupted by a server stop"}}, LogLevel::warning);
  stopping_ = false;
  for (int i = 0; i < std::max(1, config_.workers); ++i) workers_.emplace_back([this] { work(); });
}

void LocalExecutor::notify() { wake_.notify_one(); }

void LocalExecutor::stop() {
  stopping_ = true;
  wake_.notify_all();
  for (auto& worker : workers_)
    if (worker.joinable()) worker.join();
  workers_.clear();
}

void LocalExecutor::work() {
  while (!stopping_) {
    std::optional<JobRecord> job;
    try {
      job = queue_.claimNext(JobState::running, config_.max_running_per_client);
    } catch (const std::exception&) {
      job.reset();  // a busy database: try again after the wait
    }
    if (!job) {
      std::unique_lock lock(wake_mutex_);
      wake_.wait_for(lock, std::chrono::milliseconds(500));
      continue;
    }
    ++busy_;
    try {
      runJob(*job);
    } catch (const std::exception& e) {
      queue_.finish(job->id, JobState::failed,
                    "the runner could not run the job: " +
                        withoutServerPaths(e.what(), jobFolder(config_.data_dir, job->id)));
      logEvent("job_finished", {{"job", job->id}, {"state", "failed"}, {"message", e.what()}}, LogLevel::error);
    }
    --busy_;
  }
}

void LocalExecutor::runJob(const JobRecord& job) {
  const JobFolder folder = jobFolder(config_.data_dir, job.id);
  std::error_code ec;
  fs::remove_all(folder.out(), ec);  // a restarted attempt starts from a clean output folder
  fs::remove(folder.progress(), ec);
  fs::create_directories(folder.out());
  const JobLimits limits = effectiveLimits(config_, job);

  // Bakes take every core they are given; below the server's priority, the endpoint stays
  // responsive while they run.
  constexpr int kBakeNiceness = 10;
  ChildProcess child(bakeCommand(config_, job), folder.root, folder.log(), kBakeNiceness,
                     kernelDataLimit(limits.memory_bytes));
  const auto started = std::chrono::steady_clock::now();
  logEvent("job_started", {{"job", job.id}, {"executor", "local"}, {"pid", child.pid()}, {"attempt", job.attempts}});
  uint64_t peak_rss = 0;
  std::optional<Outcome> forced;  // why the worker ended the bake itself
  std::optional<std::chrono::steady_clock::time_point> terminated_at;

  while (true) {
    if (const auto status = child.wait()) {
      Outcome outcome = forced ? *forced : outcomeOfExit(*status, folder, limits);
      json progress = readProgressFile(folder.progress()).value_or(json::object());
      progress["peak_rss_bytes"] = peak_rss;
      progress["attempt"] = job.attempts;
      queue_.setProgress(job.id, progress);
      queue_.finish(job.id, outcome.state, outcome.message);
      logEvent("job_finished", {{"job", job.id}, {"executor", "local"}, {"state", stateName(outcome.state)},
                                {"message", outcome.message}, {"peak_rss_bytes", peak_rss},
                                {"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()}},
               outcome.state == JobState::failed ? LogLevel::warning : LogLevel::info);
      return;
    }
    if (stopping_) {  // ~ChildProcess kills it; the next start() queues the job again
      logEvent("job_interrupted", {{"job", job.id}, {"executor", "local"}, {"reason", "server stopping"}}, LogLevel::warning);
      return;
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    peak_rss = std::max(peak_rss, residentBytes(child.pid()));
    if (!forced) {
      if (limits.memory_bytes > 0 && peak_rss > limits.memory_bytes) {
        forced = Outcome{JobState::failed, "exceeded its memory limit of " + mib(limits.memory_bytes) +
                                               " (resident " + mib(peak_rss) + ")"};
        child.kill(SIGKILL);
      } else if (limits.wall_s > 0 && elapsed > limits.wall_s) {
        std::ostringstream limit;
        limit << limits.wall_s;
        forced = Outcome{JobState::failed, "exceeded its time limit of " + limit.str() + " s"};
        child.kill(SIGKILL);
      } else if (const auto now = queue_.get(job.id); now && now->cancel_requested) {
        forced = Outcome{JobState::cancelled, "cancelled while running"};
        child.kill(SIGTERM);
        terminated_at = std::chrono::steady_clock::now();
      } else if (auto progress = readProgressFile(folder.progress())) {
        (*progress)["peak_rss_bytes"] = peak_rss;
        (*progress)["attempt"] = job.attempts;
        queue_.setProgress(job.id, *progress);
      }
    } else if (terminated_at && std::chrono::steady_clock::now() - *terminated_at > std::chrono::seconds(2)) {
      child.kill(SIGKILL);
    }
    std::this_thread::sleep_for(config_.poll);
  }
}

}  // namespace rad::jobs
