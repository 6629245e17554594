#include "jobs/executor.h"

#include <algorithm>
#include <fstream>
#include <stdexcept>

namespace rad::jobs {

namespace fs = std::filesystem;
using nlohmann::json;

JobFolder jobFolder(const fs::path& data_dir, std::string_view id) {
  if (!isJobId(id)) throw std::invalid_argument("not a job id: " + std::string(id));
  return {data_dir / "jobs" / std::string(id)};
}

std::vector<std::string> bakeCommand(const ExecutorConfig& config, const JobRecord& job) {
  const JobFolder folder = jobFolder(config.data_dir, job.id);
  std::vector<std::string> argv{fs::absolute(config.bake_program).string(), "bake",
                                (folder.input() / job.scene).string(),     "--out",
                                folder.out().string(),                     "--progress-file",
                                folder.progress().string(),                "--confine-inputs",
                                // a retry (server restart, Slurm requeue) continues the checkpoint
                                "--resume"};
  if (fs::exists(folder.spec())) {
    argv.push_back("--config");
    argv.push_back(folder.spec().string());
  }
  return argv;
}

namespace {

// The smaller of two limits, where 0 is none.
template <typename T>
T ceiling(T spec, T server) {
  if (spec <= 0) return server;
  return server > 0 ? std::min(spec, server) : spec;
}

}  // namespace

JobLimits effectiveLimits(const ExecutorConfig& config, const JobRecord& job) {
  return {ceiling(job.limits.wall_s, config.limits.wall_s),
          ceiling(job.limits.memory_bytes, config.limits.memory_bytes)};
}

std::optional<json> readProgressFile(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  return j;
}

namespace {

void eraseAll(std::string& text, const std::string& part, const std::string& by) {
  for (size_t at = 0; !part.empty() && (at = text.find(part, at)) != std::string::npos; at += by.size())
    text.replace(at, part.size(), by);
}

}  // namespace

std::string withoutServerPaths(std::string message, const JobFolder& folder) {
  eraseAll(message, folder.input().string() + "/", "");
  eraseAll(message, folder.out().string() + "/", "");
  eraseAll(message, folder.root.string() + "/", "");
  eraseAll(message, folder.root.parent_path().parent_path().string() + "/", "DATA/");
  return message;
}

std::string failureMessageFromLog(const JobFolder& folder) {
  std::ifstream in(folder.log());
  std::string line, last;
  while (std::getline(in, line)) {
    // Progress lines ("radiosity: bake 1.0 s ...", "radiosity: phase solve") are not reasons.
    if (line.starts_with("radiosity: warning: ") || line.starts_with("radiosity: bake ") ||
        line.starts_with("radiosity: phase "))
      continue;
    if (line.starts_with("radiosity: ")) last = line.substr(11);
    else if (line.starts_with("radiosity bake: ")) last = line.substr(16);
  }
  return withoutServerPaths(last, folder);
}

}  // namespace rad::jobs
