#include "jobs/process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <system_error>
#include <thread>

namespace rad::jobs {
namespace {

namespace fs = std::filesystem;

std::vector<char*> argvPointers(std::vector<std::string>& storage) {
  std::vector<char*> args;
  for (auto& a : storage) args.push_back(a.data());
  args.push_back(nullptr);
  return args;
}

// In the child, between fork and exec: only async-signal-safe calls.
// `search_path`: look the program up in PATH (short commands such as sbatch); bakes are started
// by absolute path.
[[noreturn]] void execChild(char* const* args, const char* cwd, int out_fd, pid_t parent, int niceness,
                            bool search_path, uint64_t data_limit = 0) {
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(127);
  // The server blocks SIGTERM/SIGINT for its signal thread and ignores SIGPIPE; the child must
  // get the defaults back, or a cancel's SIGTERM would never reach it.
  sigset_t none;
  ::sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  ::signal(SIGPIPE, SIG_DFL);
  if (niceness != 0) ::setpriority(PRIO_PROCESS, 0, niceness);
  if (data_limit > 0) {
    const rlimit limit{data_limit, data_limit};
    if (::setrlimit(RLIMIT_DATA, &limit) != 0) ::_exit(125);
  }
  ::setpgid(0, 0);
  ::dup2(out_fd, STDOUT_FILENO);
  ::dup2(out_fd, STDERR_FILENO);
  const int null_fd = ::open("/dev/null", O_RDONLY);
  if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
  if (cwd != nullptr && ::chdir(cwd) != 0) ::_exit(126);
  if (search_path) ::execvp(args[0], args);
  else ::execv(args[0], args);
  ::_exit(127);
}

}  // namespace

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const fs::path& cwd, const fs::path& log,
                           int niceness, uint64_t data_limit_bytes) {
  std::vector<std::string> storage = argv;
  const auto args = argvPointers(storage);
  const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) throw std::system_error(errno, std::generic_category(), log.string());
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ == 0) execChild(args.data(), cwd.c_str(), log_fd, parent, niceness, false, data_limit_bytes);
  const int fork_errno = errno;
  ::close(log_fd);
  if (pid_ < 0) throw std::system_error(fork_errno, std::generic_category(), "fork");
}

ChildProcess::~ChildProcess() {
  if (!reaped_) {
    kill(SIGKILL);
    wait(true);
  }
}

void ChildProcess::kill(int signal) const {
  if (!reaped_) ::kill(-pid_, signal);
}

std::optional<int> ChildProcess::wait(bool block) {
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

CommandResult runCommand(const std::vector<std::string>& argv, std::chrono::seconds timeout) {
  std::vector<std::string> storage = argv;
  const auto args = argvPointers(storage);
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) return {};
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) execChild(args.data(), nullptr, pipe_fds[1], parent, 0, true);
  ::close(pipe_fds[1]);
  if (pid < 0) {
    ::close(pipe_fds[0]);
    return {};
  }
  CommandResult result;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  ::fcntl(pipe_fds[0], F_SETFL, O_NONBLOCK);
  char buffer[4096];
  bool open = true;
  while (open && std::chrono::steady_clock::now() < deadline) {
    const ssize_t n = ::read(pipe_fds[0], buffer, sizeof buffer);
    if (n > 0) result.output.append(buffer, static_cast<size_t>(n));
    else if (n == 0) open = false;
    else if (errno == EAGAIN) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    else if (errno != EINTR) open = false;
  }
  ::close(pipe_fds[0]);
  if (open) ::kill(-pid, SIGKILL);  // timed out
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = !open && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

uint64_t residentBytes(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.starts_with("VmRSS:")) return std::stoull(line.substr(6)) * 1024u;
  return 0;
}

}  // namespace rad::jobs
