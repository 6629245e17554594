// libFuzzer target: POST /v1/jobs's body. Any bytes are a multipart/form-data body (boundary
// "fuzzboundary"), parsed by cpp-httplib and received by the service's UploadReceiver
// (service/upload_receiver.h): part names, file names, the glTF's bounds, nesting and UTF-8
// checks, the spec. Checked: nothing is written outside the staging folder, an accepted upload
// has its scene there, a refusal is a 4xx/5xx whose message holds no server path, and the
// folder is gone once the receiver is. A violated check aborts; so do crashes and sanitizer
// reports.
#include "service/upload_receiver.h"
#include "tests/fuzz/in_process_server.h"
#include "tests/fuzz/temp_folder.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

namespace {

namespace fs = std::filesystem;

constexpr uint64_t kMaxUpload = 1 << 20;

// Whether this input itself holds the server's folder: a refusal may quote the client's own
// bytes (a file name), and the fuzzer learns the folder's name from the comparisons it sees.
bool input_names_root = false;

void check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "http_upload_fuzz: check failed: %s\n", what);
  std::abort();
}

// Whether every entry under `root` is `staging` or inside it.
bool onlyUnder(const fs::path& root, const fs::path& staging) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const auto rel = it->path().lexically_relative(staging);
    if (rel.empty() || *rel.begin() == "..") return false;
  }
  return !ec;
}

std::unique_ptr<rad::fuzz::InProcessServer> makeServer(const fs::path& root) {
  auto server = std::make_unique<rad::fuzz::InProcessServer>();
  server->set_payload_max_length(kMaxUpload);
  server->Post("/v1/jobs", [root](const httplib::Request&, httplib::Response& res, const httplib::ContentReader& reader) {
    const fs::path staging = root / "staging";
    {
      rad::service::UploadReceiver upload(staging, kMaxUpload);
      // Small limits, so that the fuzzer reaches them.
      const auto refusal = upload.receive(reader, {.max_json_bytes = 64 * 1024, .max_accessor_elements = 1 << 16});
      check(onlyUnder(root, staging), "a file written outside the staging folder");
      if (refusal) {
        check(refusal->status >= 400 && refusal->status < 600, "a refusal that is not an error status");
        check(input_names_root || refusal->message.find(root.string()) == std::string::npos,
              "a server path in a refusal");
        res.status = refusal->status;
      } else {
        check(upload.scene().has_value(), "an upload accepted without a scene");
        check(fs::is_regular_file(staging / *upload.scene()), "an accepted scene not in the staging folder");
        res.status = 201;
      }
    }
    check(!fs::exists(staging), "the staging folder left behind");
  });
  return server;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const rad::fuzz::TempFolder root("http_upload_fuzz");
  static const auto server = makeServer(root.path());
  const std::string head =
      "POST /v1/jobs HTTP/1.1\r\nHost: fuzz\r\nContent-Type: multipart/form-data; boundary=fuzzboundary\r\n"
      "Content-Length: " + std::to_string(size) + "\r\n\r\n";
  const std::string body(reinterpret_cast<const char*>(data), size);
  input_names_root = body.find(root.path().string()) != std::string::npos;
  server->answer(head + body);
  return 0;
}
