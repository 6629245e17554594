#include "service/upload_receiver.h"

#include "engine/core/types.h"
#include "jobs/job_spec.h"
#include "service/connection_stream.h"

namespace rad::service {
namespace {

namespace fs = std::filesystem;

constexpr size_t kMaxParts = 10000;
constexpr uint64_t kMaxSpecBytes = 1 << 20;

std::string withoutPrefix(std::string text, const std::string& prefix) {
  for (size_t at; !prefix.empty() && (at = text.find(prefix)) != std::string::npos;) text.erase(at, prefix.size());
  return text;
}

// The limits of the upload's spec; throws InputError saying what is wrong with it.
jobs::JobLimits uploadedSpecLimits(const fs::path& folder) {
  const fs::path file = folder / ".spec.json";
  if (fs::file_size(file) > kMaxSpecBytes) throw InputError("larger than " + std::to_string(kMaxSpecBytes) + " bytes");
  const auto spec = jobs::readJobSpecFile(file, {}, jobs::SpecPaths::confined);
  if (spec.points && !fs::is_regular_file(*spec.points))
    throw InputError("points: '" + spec.points->string() + "' is not among the uploaded files");
  return {spec.limits.wall_s, spec.limits.memory_bytes};
}

}  // namespace

UploadReceiver::UploadReceiver(fs::path folder, uint64_t max_bytes) : folder_(std::move(folder)), max_bytes_(max_bytes) {
  fs::create_directories(folder_);
}

UploadReceiver::~UploadReceiver() {
  std::error_code ec;
  out_.reset();
  if (!kept_) fs::remove_all(folder_, ec);
}

std::optional<Refusal> UploadReceiver::receive(const httplib::ContentReader& reader, const jobs::UploadLimits& limits) {
  const bool complete = reader([&](const httplib::MultipartFormData& part) { return beginPart(part); },
                               [&](const char* data, size_t length) { return write(data, length); });
  out_.reset();
  if (error_) return error_;
  if (!complete) {
    const std::string& slow = readFailureOnThisThread();
    return Refusal{slow.empty() ? 400 : 408, slow.empty() ? "the multipart body is malformed or truncated" : slow};
  }
  if (!scene_) return Refusal{400, "missing part 'scene' (a .gltf or .glb file)"};
  return check(limits);
}

std::optional<Refusal> UploadReceiver::check(const jobs::UploadLimits& limits) {
  const std::string staging = folder_.string() + "/";
  try {
    jobs::checkGltfUpload(folder_ / *scene_, folder_, limits);
  } catch (const InputError& e) {
    return Refusal{400, "part 'scene': " + withoutPrefix(e.what(), staging)};
  }
  try {
    if (has_spec_) limits_ = uploadedSpecLimits(folder_);
  } catch (const InputError& e) {
    return Refusal{400, "part 'spec': " + withoutPrefix(withoutPrefix(e.what(), staging), ".spec.json: ")};
  }
  return std::nullopt;
}

bool UploadReceiver::beginPart(const httplib::MultipartFormData& part) {
  out_.reset();
  if (++parts_ > kMaxParts) return reject(400, "more than " + std::to_string(kMaxParts) + " parts");
  if (part.name != "scene" && part.name != "file" && part.name != "spec")
    return reject(400, "unknown part '" + part.name + "' (valid: scene, file, spec)");
  std::string name;
  if (part.name == "spec") {
    if (has_spec_) return reject(400, "more than one 'spec' part");
    has_spec_ = true;
    name = ".spec.json";
  } else {
    const auto safe = jobs::safeUploadName(part.filename);
    if (!safe)
      return reject(400, "part '" + part.name + "': file name '" + part.filename +
                             "' is not a plain relative name (letters, digits, . _ - +; no '..', no leading '.')");
    name = *safe;
    if (part.name == "scene") {
      if (scene_) return reject(400, "more than one 'scene' part");
      const std::string ext = fs::path(name).extension().string();
      if (ext != ".gltf" && ext != ".glb") return reject(400, "part 'scene': '" + name + "' is not a .gltf or .glb file");
      scene_ = name;
    }
  }
  const fs::path target = folder_ / name;
  if (fs::exists(target)) return reject(400, "file '" + name + "' is uploaded twice");
  fs::create_directories(target.parent_path());
  out_ = std::make_unique<std::ofstream>(target, std::ios::binary);
  if (!*out_) return reject(500, "cannot store the upload");
  return true;
}

bool UploadReceiver::write(const char* data, size_t length) {
  bytes_ += length;
  if (bytes_ > max_bytes_) return reject(413, "the upload is larger than " + std::to_string(max_bytes_) + " bytes");
  if (!out_) return reject(400, "data outside a part");
  out_->write(data, static_cast<std::streamsize>(length));
  if (!*out_) return reject(500, "cannot store the upload (disk full?)");
  return true;
}

bool UploadReceiver::reject(int status, std::string message) {
  if (!error_) error_ = Refusal{status, std::move(message)};
  return false;
}

}  // namespace rad::service
