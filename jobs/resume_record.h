#pragma once
// What `radiosity resume DIR` needs to run the same bake again: DIR/resume.json holds the bake's
// arguments, the folder they are relative to, and the scene's size and checksum (a changed scene
// is refused). `bake --resume` (the job runner's form, the same command after a crash or a Slurm
// requeue) continues only when the record names this very command.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace rad::jobs {

// isBakeStateFile (engine/bake.h) keeps it, and its temporary, out of what the job server serves.
inline constexpr const char* kResumeFile = "resume.json";

// Writes out_dir/resume.json (creating out_dir) for a bake of `scene` run with `args`, from the
// current folder; written whole or not at all.
void writeResumeRecord(const std::filesystem::path& out_dir, const std::filesystem::path& scene,
                       std::span<const std::string> args);

// Whether out_dir's record names exactly these arguments, this folder and this unchanged scene.
bool sameBakeRecorded(const std::filesystem::path& out_dir, std::span<const std::string> args,
                      const std::filesystem::path& scene);

// A bake folder's record, read back by `radiosity resume`.
class ResumeRecord {
 public:
  // Reads dir/resume.json and makes the folder the bake was started in the current one, since
  // its arguments' relative paths are relative to it. Throws InputError.
  static ResumeRecord enter(const std::filesystem::path& dir);

  const std::vector<std::string>& args() const { return args_; }
  // Throws InputError when `scene` is not the one the bake began with.
  void checkSceneUnchanged(const std::filesystem::path& scene) const;

 private:
  nlohmann::json saved_;
  std::vector<std::string> args_;
};

}  // namespace rad::jobs
