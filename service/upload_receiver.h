#pragma once
// POST /v1/jobs's body: a multipart upload streamed part by part into a staging folder, then
// checked (file names kept inside the folder, the glTF's bounds and JSON, the spec) before any
// job exists. Needs no queue or socket, so the libFuzzer target tests/fuzz/http_upload_fuzz.cpp
// drives it through the library's own multipart parsing.
#include "jobs/job_queue.h"
#include "jobs/upload_check.h"

#include <httplib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

namespace rad::service {

// An answer of 400 and above: its status and message (no server paths in it).
struct Refusal {
  int status;
  std::string message;
};

class UploadReceiver {
 public:
  // `folder` is created, and removed again on destruction unless keep() was called.
  UploadReceiver(std::filesystem::path folder, uint64_t max_bytes);
  ~UploadReceiver();
  UploadReceiver(const UploadReceiver&) = delete;
  UploadReceiver& operator=(const UploadReceiver&) = delete;

  // Reads the whole body through `reader` and checks it; the refusal, or nothing when the folder
  // holds a scene (scene()) and the spec's limits are in limits().
  std::optional<Refusal> receive(const httplib::ContentReader& reader, const jobs::UploadLimits& limits);

  void keep() { kept_ = true; }
  const std::filesystem::path& folder() const { return folder_; }
  const std::optional<std::string>& scene() const { return scene_; }
  const jobs::JobLimits& limits() const { return limits_; }

 private:
  bool beginPart(const httplib::MultipartFormData& part);
  bool write(const char* data, size_t length);
  std::optional<Refusal> check(const jobs::UploadLimits& limits);
  bool reject(int status, std::string message);

  std::filesystem::path folder_;
  uint64_t max_bytes_;
  uint64_t bytes_ = 0;
  size_t parts_ = 0;
  std::unique_ptr<std::ofstream> out_;
  std::optional<std::string> scene_;
  bool has_spec_ = false;
  bool kept_ = false;
  jobs::JobLimits limits_;
  std::optional<Refusal> error_;
};

}  // namespace rad::service
