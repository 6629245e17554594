#include "jobs/runner.h"

#include "jobs/progress.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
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

// Resident memory of a process, from /proc (0 when it is gone).
uint64_t residentBytes(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.starts_with("VmRSS:")) return std::stoull(line.substr(6)) * 1024u;
  return 0;
}

// A child process in its own process group, killed and reaped if still running when this goes
// out of scope.
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const fs::path& cwd, const fs::path& log) {
    std::vector<char*> args;
    std::vector<std::string> storage = argv;
    for (auto& a : storage) args.push_back(a.data());
    args.push_back(nullptr);
    const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log_fd < 0) throw std::system_error(errno, std::generic_category(), log.string());
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ == 0) {
      // Only async-signal-safe calls between fork and exec.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);
      // The server blocks SIGTERM/SIGINT for its signal thread and ignores SIGPIPE; the bake
      // must get the defaults back, or a cancel's SIGTERM would never reach it.
      sigset_t none;
      ::sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      ::signal(SIGPIPE, SIG_DFL);
      // Bakes take every core they are given; below the server's priority, the endpoint stays
      // responsive while they run.
      ::setpriority(PRIO_PROCESS, 0, 10);
      ::setpgid(0, 0);
      ::dup2(log_fd, STDOUT_FILENO);
      ::dup2(log_fd, STDERR_FILENO);
      const int null_fd = ::open("/dev/null", O_RDONLY);
      if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
      if (::chdir(cwd.c_str()) != 0) ::_exit(126);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    const int fork_errno = errno;
    ::close(log_fd);
    if (pid_ < 0) throw std::system_error(fork_errno, std::generic_category(), "fork");
  }
  ~ChildProcess() {
    if (!reaped_) {
      kill(SIGKILL);
      wait(true);
    }
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  void kill(int signal) const {
    if (!reaped_) ::kill(-pid_, signal);
  }
  // The wait status once the child has ended; nothing while it runs (unless `block`).
  std::optional<int> wait(bool block = false) {
    if (reaped_) return status_;
    int status = 0;
    pid_t r;
    do {
      r = ::waitpid(pid_, &status, block ? 0 : WNOHANG);
    } while (r < 0 && errno == EINTR);
    if (r == 0) return std::nullopt;
    reaped_ = true;
    status_ = r < 0 ? 0 : status;
    return status_;
  }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

std::optional<json> readProgress(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  return j;
}

struct Outcome {
  JobState state;
  std::string message;
};

Outcome outcomeOfExit(int status, const fs::path& log) {
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {JobState::succeeded, ""};
  std::string reason = failureMessageFromLog(log);
  if (WIFSIGNALED(status)) {
    const std::string signal = "the bake was killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
                               strsignal(WTERMSIG(status)) + ")";
    return {JobState::failed, reason.empty() ? signal : signal + ": " + reason};
  }
  if (reason.empty()) reason = "the bake exited with status " + std::to_string(WEXITSTATUS(status));
  return {JobState::failed, reason};
}

}  // namespace

JobFolder jobFolder(const fs::path& data_dir, std::string_view id) {
  if (!isJobId(id)) throw std::invalid_argument("not a job id: " + std::string(id));
  return {data_dir / "jobs" / std::string(id)};
}

std::vector<std::string> bakeCommand(const RunnerConfig& config, const JobRecord& job) {
  const JobFolder folder = jobFolder(config.data_dir, job.id);
  std::vector<std::string> argv{fs::absolute(config.bake_program).string(), "bake",
                                (folder.input() / job.scene).string(),     "--out",
                                folder.out().string(),                     "--progress-file",
                                folder.progress().string(),                "--confine-inputs"};
  if (fs::exists(folder.spec())) {
    argv.push_back("--config");
    argv.push_back(folder.spec().string());
  }
  return argv;
}

std::string failureMessageFromLog(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    // Progress lines ("radiosity: bake 1.0 s ...", "radiosity: phase solve") are not reasons.
    if (line.starts_with("radiosity: warning: ") || line.starts_with("radiosity: bake ") ||
        line.starts_with("radiosity: phase "))
      continue;
    if (line.starts_with("radiosity: ")) last = line.substr(11);
    else if (line.starts_with("radiosity bake: ")) last = line.substr(16);
  }
  return last;
}

Runner::Runner(JobQueue& queue, RunnerConfig config) : queue_(queue), config_(std::move(config)) {}

Runner::~Runner() { stop(); }

void Runner::start() {
  queue_.requeueInterrupted(config_.max_attempts);
  stopping_ = false;
  for (int i = 0; i < std::max(1, config_.workers); ++i) workers_.emplace_back([this] { work(); });
}

void Runner::notify() { wake_.notify_one(); }

void Runner::stop() {
  stopping_ = true;
  wake_.notify_all();
  for (auto& worker : workers_)
    if (worker.joinable()) worker.join();
  workers_.clear();
}

void Runner::work() {
  while (!stopping_) {
    std::optional<JobRecord> job;
    try {
      job = queue_.claimNext();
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
      queue_.finish(job->id, JobState::failed, std::string("the runner could not run the job: ") + e.what());
    }
    --busy_;
  }
}

void Runner::runJob(const JobRecord& job) {
  const JobFolder folder = jobFolder(config_.data_dir, job.id);
  std::error_code ec;
  fs::remove_all(folder.out(), ec);  // a restarted attempt starts from a clean output folder
  fs::remove(folder.progress(), ec);
  fs::create_directories(folder.out());
  const JobLimits limits{job.limits.wall_s > 0 ? job.limits.wall_s : config_.default_limits.wall_s,
                         job.limits.memory_bytes > 0 ? job.limits.memory_bytes : config_.default_limits.memory_bytes};

  ChildProcess child(bakeCommand(config_, job), folder.root, folder.log());
  const auto started = std::chrono::steady_clock::now();
  uint64_t peak_rss = 0;
  std::optional<Outcome> forced;  // why the worker ended the bake itself
  std::optional<std::chrono::steady_clock::time_point> terminated_at;

  while (true) {
    if (const auto status = child.wait()) {
      Outcome outcome = forced ? *forced : outcomeOfExit(*status, folder.log());
      json progress = readProgress(folder.progress()).value_or(json::object());
      progress["peak_rss_bytes"] = peak_rss;
      progress["attempt"] = job.attempts;
      queue_.setProgress(job.id, progress);
      queue_.finish(job.id, outcome.state, outcome.message);
      return;
    }
    if (stopping_) return;  // ~ChildProcess kills it; the next start() queues the job again
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    peak_rss = std::max(peak_rss, residentBytes(child.pid()));
    if (!forced) {
      if (limits.memory_bytes > 0 && peak_rss > limits.memory_bytes) {
        forced = Outcome{JobState::failed, "exceeded its memory limit of " + mib(limits.memory_bytes) +
                                               " (resident " + mib(peak_rss) + ")"};
        child.kill(SIGKILL);
      } else if (limits.wall_s > 0 && elapsed > limits.wall_s) {
        forced = Outcome{JobState::failed, "exceeded its time limit of " + std::to_string(limits.wall_s) + " s"};
        child.kill(SIGKILL);
      } else if (const auto now = queue_.get(job.id); now && now->cancel_requested) {
        forced = Outcome{JobState::cancelled, "cancelled while running"};
        child.kill(SIGTERM);
        terminated_at = std::chrono::steady_clock::now();
      } else if (auto progress = readProgress(folder.progress())) {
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
