#pragma once
// Child processes started from an argv vector (never through a shell, so no text of a user's is
// ever parsed as a command): a long-running bake the local executor watches, and short commands
// (sbatch, squeue, ...) whose output the Slurm executor reads.
#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace rad::jobs {

// A child in its own process group, killed with its group and reaped if still running when this
// goes out of scope. It dies with the thread that started it (PR_SET_PDEATHSIG), runs at
// `niceness`, with default signal handling, stdin from /dev/null and stdout+stderr to `log`;
// with `data_limit_bytes`, the kernel refuses it more writable private memory (RLIMIT_DATA).
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const std::filesystem::path& cwd,
               const std::filesystem::path& log, int niceness = 0, uint64_t data_limit_bytes = 0);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  void kill(int signal) const;
  // The wait status once the child has ended; nothing while it runs (unless `block`).
  std::optional<int> wait(bool block = false);

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

struct CommandResult {
  int exit_code = -1;  // -1: did not start, killed, or timed out
  std::string output;  // stdout and stderr together
};

// Runs a short command to its end (killed after `timeout`) and returns its exit code and output.
CommandResult runCommand(const std::vector<std::string>& argv,
                         std::chrono::seconds timeout = std::chrono::seconds(60));

// Resident memory of a process, from /proc (0 when it is gone).
uint64_t residentBytes(pid_t pid);

}  // namespace rad::jobs
