#include "jobs/resume_record.h"

#include "engine/bake.h"
#include "engine/core/types.h"
#include "storage/checksum.h"

#include <array>
#include <fstream>
#include <string_view>
#include <system_error>

namespace rad::jobs {
namespace {

namespace fs = std::filesystem;

static_assert(isBakeStateFile(kResumeFile) && isBakeStateFile(std::string_view("resume.json.tmp")),
              "the job server must not serve the resume record");

uint64_t fileChecksum(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  storage::Checksum sum;
  std::array<char, 1 << 16> buffer{};
  while (in.read(buffer.data(), buffer.size()) || in.gcount() > 0) sum.add(buffer.data(), static_cast<size_t>(in.gcount()));
  return sum.value;
}

}  // namespace

void writeResumeRecord(const fs::path& out_dir, const fs::path& scene, std::span<const std::string> args) {
  fs::create_directories(out_dir);
  const nlohmann::json resume = {{"version", 1},
                                 {"cwd", fs::current_path().string()},
                                 {"args", std::vector<std::string>(args.begin(), args.end())},
                                 {"scene_bytes", fs::file_size(scene)},
                                 {"scene_checksum", fileChecksum(scene)}};
  const fs::path path = out_dir / kResumeFile, temp = path.string() + ".tmp";
  std::ofstream(temp) << resume.dump(2) << "\n";
  fs::rename(temp, path);
}

bool sameBakeRecorded(const fs::path& out_dir, std::span<const std::string> args, const fs::path& scene) {
  std::ifstream in(out_dir / kResumeFile);
  if (!in) return false;
  const nlohmann::json saved = nlohmann::json::parse(in, nullptr, false);
  return !saved.is_discarded() && saved.value("version", 0) == 1 &&
         saved.value("cwd", std::string()) == fs::current_path().string() &&
         saved.value("args", std::vector<std::string>()) == std::vector<std::string>(args.begin(), args.end()) &&
         saved.value("scene_bytes", uint64_t{0}) == fs::file_size(scene) &&
         saved.value("scene_checksum", uint64_t{0}) == fileChecksum(scene);
}

ResumeRecord ResumeRecord::enter(const fs::path& dir) {
  const fs::path file = dir / kResumeFile;
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": missing: " + dir.string() + " is not the folder of a bake");
  ResumeRecord record;
  const nlohmann::json& saved = record.saved_ = nlohmann::json::parse(in, nullptr, false);
  if (saved.is_discarded() || saved.value("version", 0) != 1 || !saved.contains("args") || !saved["args"].is_array())
    throw InputError(file.string() + ": not a resume file of this program");
  std::error_code ec;
  fs::current_path(saved.value("cwd", dir.string()), ec);
  if (ec) throw InputError(file.string() + ": the bake's folder " + saved.value("cwd", std::string()) + " is gone");
  record.args_ = saved["args"].get<std::vector<std::string>>();
  return record;
}

void ResumeRecord::checkSceneUnchanged(const fs::path& scene) const {
  if (fs::file_size(scene) != saved_.value("scene_bytes", uint64_t{0}) ||
      fileChecksum(scene) != saved_.value("scene_checksum", uint64_t{0}))
    throw InputError(scene.string() + ": the scene has changed since the bake began; bake it again");
}

}  // namespace rad::jobs
