#include "jobs/slurm_executor.h"

#include "jobs/log.h"
#include "jobs/process.h"

#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace rad::jobs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Runs the command line it is given: sbatch passes the bake's argv to it as arguments, so the
// batch script never holds any text of the job's.
constexpr const char* kWrapper = "#!/bin/sh\n# written by radiosity serve --executor slurm\nexec \"$@\"\n";

std::string trimmed(std::string text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  size_t start = 0;
  while (start < text.size() && std::isspace(static_cast<unsigned char>(text[start]))) ++start;
  return text.substr(start);
}

std::string firstLine(const std::string& text) { return trimmed(text.substr(0, text.find('\n'))); }

// "KEY=value" from `scontrol show job -o` output.
std::string scontrolField(const std::string& text, const std::string& key) {
  const std::string needle = key + "=";
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) {
    if (at != 0 && !std::isspace(static_cast<unsigned char>(text[at - 1]))) continue;
    const size_t start = at + needle.size();
    return text.substr(start, text.find_first_of(" \n", start) - start);
  }
  return "";
}

bool logSays(const fs::path& log, const std::string& phrase) {
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line))
    if (line.find(phrase) != std::string::npos) return true;
  return false;
}

}  // namespace

SlurmPhase slurmPhase(std::string_view s) {
  for (const auto* waiting : {"PENDING", "CONFIGURING", "REQUEUED", "REQUEUE_HOLD", "REQUEUE_FED", "SUSPENDED",
                              "PREEMPTED", "RESV_DEL_HOLD", "STOPPED", "SIGNALING", "RESIZING"})
    if (s == waiting) return SlurmPhase::waiting;
  if (s == "RUNNING" || s == "COMPLETING" || s == "STAGE_OUT") return SlurmPhase::running;
  if (s == "COMPLETED") return SlurmPhase::succeeded;
  if (s == "CANCELLED") return SlurmPhase::cancelled;
  for (const auto* failed : {"FAILED", "TIMEOUT", "OUT_OF_MEMORY", "NODE_FAIL", "BOOT_FAIL", "DEADLINE", "SPECIAL_EXIT"})
    if (s == failed) return SlurmPhase::failed;
  return SlurmPhase::unknown;
}

std::vector<std::string> sbatchCommand(const ExecutorConfig& config, const SlurmConfig& slurm, const JobRecord& job,
                                       const fs::path& wrapper) {
  const JobFolder folder = jobFolder(config.data_dir, job.id);
  const JobLimits limits = effectiveLimits(config, job);
  std::vector<std::string> argv{"sbatch", "--parsable", "--requeue", "--job-name=radiosity-" + job.id,
                                "--chdir=" + folder.root.string(), "--output=" + folder.log().string(),
                                "--open-mode=append"};
  if (!slurm.partition.empty()) argv.push_back("--partition=" + slurm.partition);
  if (limits.memory_bytes > 0)
    argv.push_back("--mem=" + std::to_string((limits.memory_bytes + 1048575) / 1048576) + "M");
  if (limits.wall_s > 0) argv.push_back("--time=" + std::to_string(static_cast<long>(std::ceil(limits.wall_s / 60.0))));
  argv.insert(argv.end(), slurm.extra_sbatch.begin(), slurm.extra_sbatch.end());
  argv.push_back(wrapper.string());
  const auto bake = bakeCommand(config, job);
  argv.insert(argv.end(), bake.begin(), bake.end());
  return argv;
}

SlurmExecutor::SlurmExecutor(JobQueue& queue, ExecutorConfig config, SlurmConfig slurm)
    : queue_(queue), config_(std::move(config)), slurm_(std::move(slurm)), wrapper_(config_.data_dir / "slurm-job.sh") {}

SlurmExecutor::~SlurmExecutor() { stop(); }

void SlurmExecutor::start() {
  {
    std::ofstream out(wrapper_, std::ios::trunc);
    out << kWrapper;
  }
  ::chmod(wrapper_.c_str(), 0755);
  const CommandResult probe = runCommand({"squeue", "--version"}, std::chrono::seconds(10));
  if (probe.exit_code != 0)
    throw std::runtime_error("--executor slurm: squeue does not run (" + firstLine(probe.output) +
                             "); install Slurm's client commands and set SLURM_CONF");
  stopping_ = false;
  thread_ = std::thread([this] { loop(); });
}

void SlurmExecutor::notify() { wake_.notify_one(); }

void SlurmExecutor::stop() {
  stopping_ = true;
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

ExecutorStatus SlurmExecutor::status() const { return {"slurm", running_.load(), waiting_.load()}; }

void SlurmExecutor::loop() {
  while (!stopping_) {
    try {
      submitQueued();
      size_t running = 0, waiting = 0;
      for (const auto& job : queue_.withExecutorRef()) {
        track(job);
        (job.state == JobState::running ? running : waiting) += 1;
      }
      running_ = running;
      waiting_ = waiting;
    } catch (const std::exception& e) {
      logEvent("executor_error", {{"executor", "slurm"}, {"message", e.what()}}, LogLevel::error);
    }
    std::unique_lock lock(wake_mutex_);
    wake_.wait_for(lock, slurm_.poll);
  }
}

void SlurmExecutor::submitQueued() {
  // Claimed as queued: the job shows as running only once Slurm runs it.
  while (auto job = queue_.claimNext(JobState::queued, config_.max_running_per_client)) {
    const JobFolder folder = jobFolder(config_.data_dir, job->id);
    std::error_code ec;
    fs::remove_all(folder.out(), ec);
    fs::remove(folder.progress(), ec);
    fs::create_directories(folder.out());
    const CommandResult r = runCommand(sbatchCommand(config_, slurm_, *job, wrapper_));
    const std::string id = firstLine(r.output).substr(0, firstLine(r.output).find(';'));
    if (r.exit_code != 0 || id.empty() || id.find_first_not_of("0123456789_") != std::string::npos) {
      queue_.finish(job->id, JobState::failed, "sbatch refused the job: " + firstLine(r.output));
      logEvent("job_finished", {{"job", job->id}, {"state", "failed"}, {"message", "sbatch refused the job"}}, LogLevel::warning);
      continue;
    }
    queue_.setExecutorRef(job->id, id);
    // A cancel that came while sbatch ran found a queued job without a Slurm id and ended it.
    if (const auto now = queue_.get(job->id); now && now->state == JobState::cancelled)
      runCommand({"scancel", id}, std::chrono::seconds(30));
    logEvent("job_started", {{"job", job->id}, {"executor", "slurm"}, {"slurm_job", id}, {"attempt", job->attempts}});
  }
}

SlurmState SlurmExecutor::stateOf(const std::string& slurm_id) const {
  const CommandResult q = runCommand({"squeue", "-h", "-j", slurm_id, "-o", "%T|%r"}, std::chrono::seconds(30));
  const std::string line = firstLine(q.output);
  if (q.exit_code == 0 && !line.empty() && line.find('|') != std::string::npos)
    return {line.substr(0, line.find('|')), line.substr(line.find('|') + 1)};
  // Gone from the queue: scontrol remembers it for MinJobAge, sacct for as long as accounting does.
  const CommandResult c = runCommand({"scontrol", "show", "job", "-o", slurm_id}, std::chrono::seconds(30));
  if (c.exit_code == 0) {
    const std::string state = scontrolField(c.output, "JobState");
    if (!state.empty()) return {state, scontrolField(c.output, "Reason")};
  }
  const CommandResult a = runCommand({"sacct", "-n", "-P", "-X", "-j", slurm_id, "-o", "State,Reason"}, std::chrono::seconds(30));
  const std::string row = firstLine(a.output);
  if (a.exit_code == 0 && !row.empty()) {
    std::string state = row.substr(0, row.find('|'));
    state = state.substr(0, state.find(' '));  // "CANCELLED by 0"
    return {state, row.find('|') == std::string::npos ? "" : row.substr(row.find('|') + 1)};
  }
  return {};
}

std::string SlurmExecutor::failureMessage(const JobRecord& job, const SlurmState& state) const {
  const JobFolder folder = jobFolder(config_.data_dir, job.id);
  std::string message = "Slurm job " + job.executor_ref + " ended " + state.name;
  if (logSays(folder.log(), "Exceeded job memory limit") || state.name == "OUT_OF_MEMORY")
    message += ": killed by Slurm for exceeding its memory limit (--mem)";
  else if (state.name == "TIMEOUT")
    message += ": killed by Slurm at its time limit (--time)";
  const std::string bake_error = failureMessageFromLog(folder);
  if (!bake_error.empty()) message += ": " + bake_error;
  return message;
}

void SlurmExecutor::finish(const JobRecord& job, JobState state, const std::string& message) {
  queue_.finish(job.id, state, message);
  logEvent("job_finished", {{"job", job.id}, {"executor", "slurm"}, {"slurm_job", job.executor_ref},
                            {"state", stateName(state)}, {"message", message}},
           state == JobState::failed ? LogLevel::warning : LogLevel::info);
}

void SlurmExecutor::track(const JobRecord& job) {
  const JobFolder folder = jobFolder(config_.data_dir, job.id);
  if (job.cancel_requested) runCommand({"scancel", job.executor_ref}, std::chrono::seconds(30));
  const SlurmState state = stateOf(job.executor_ref);
  if (auto progress = readProgressFile(folder.progress())) {
    (*progress)["slurm_job"] = job.executor_ref;
    (*progress)["slurm_state"] = state.name;
    queue_.setProgress(job.id, *progress);
  }
  switch (slurmPhase(state.name)) {
    case SlurmPhase::waiting: return queue_.setWaiting(job.id, true);
    case SlurmPhase::running: return queue_.setWaiting(job.id, false);
    case SlurmPhase::succeeded: return finish(job, JobState::succeeded, "");
    case SlurmPhase::cancelled:
      return job.cancel_requested ? finish(job, JobState::cancelled, "cancelled (scancel)")
                                  : finish(job, JobState::failed, failureMessage(job, state));
    case SlurmPhase::failed: return finish(job, JobState::failed, failureMessage(job, state));
    case SlurmPhase::unknown:
      if (state.name.empty())
        return finish(job, JobState::failed, "Slurm job " + job.executor_ref + " is unknown to Slurm");
      return;  // a state this program does not know yet: look again next time
  }
}

}  // namespace rad::jobs
