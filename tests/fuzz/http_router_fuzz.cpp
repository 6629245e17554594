// libFuzzer target: the endpoint's route dispatch. Any bytes are one connection's requests
// (request lines, paths, queries, headers, bodies), parsed by cpp-httplib and dispatched to the
// service's route table (service/http_routes.h) with handlers that use the service's own
// readings of job ids, pages, artifact names, tokens and body sizes, and check what they give:
// an artifact file is inside the job's output folder and never the bake's state, a page is in
// bounds. A violated check aborts; so do crashes and sanitizer reports.
#include "engine/bake.h"
#include "jobs/job_id.h"
#include "service/http_routes.h"
#include "tests/fuzz/in_process_server.h"
#include "tests/fuzz/temp_folder.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string_view>

namespace {

namespace fs = std::filesystem;
using rad::service::RouteHandlers;

constexpr uint64_t kMaxUpload = 1 << 20;

void check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "http_router_fuzz: check failed: %s\n", what);
  std::abort();
}

// A job's output folder as a bake leaves it: artifacts, the bake's state, and a link out.
fs::path makeOutFolder(const fs::path& root) {
  const fs::path out = root / "out";
  fs::create_directories(out / "lightmaps");
  for (const char* name : {"report.json", "lightmaps/a.exr", "resume.json", "checkpoint.sqlite", "checkpoint.sqlite-wal"})
    std::ofstream(out / name) << "x";
  std::ofstream(root / "secret") << "x";
  fs::create_symlink(root / "secret", out / "link");
  return out;
}

// Whether `file` lies inside `out` once links are followed.
bool inside(const fs::path& out, const fs::path& file) {
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(file, ec);
  if (ec) return false;
  const auto rel = real.lexically_relative(out);
  return !rel.empty() && *rel.begin() != "..";
}

std::unique_ptr<rad::fuzz::InProcessServer> makeServer(const fs::path& out) {
  auto server = std::make_unique<rad::fuzz::InProcessServer>();
  server->set_payload_max_length(kMaxUpload);
  server->set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!rad::service::declaredBodyFits(req, kMaxUpload)) {
      res.status = 413;
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.path == "/healthz") return httplib::Server::HandlerResponse::Unhandled;
    const auto token = rad::service::bearerToken(req);
    check(!token || req.get_header_value("Authorization") == "Bearer " + *token, "bearer token");
    if (token != "t") {
      res.status = 401;
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  const auto job = [](const httplib::Request& req, httplib::Response& res) {
    check(req.matches.size() >= 2, "a job route without its id");
    const std::string id = req.matches[1];
    res.status = rad::jobs::isJobId(id) ? 200 : 404;
    if (res.status == 200) check(id.find_first_of("/.\\") == std::string::npos, "a job id with path characters");
  };
  RouteHandlers handlers;
  handlers.health = [](const httplib::Request&, httplib::Response& res) { res.status = 200; };
  handlers.submit = [](const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
    if (!req.is_multipart_form_data()) {
      res.status = 415;
      return;
    }
    uint64_t bytes = 0;
    const bool complete = reader([](const httplib::MultipartFormData&) { return true; },
                                 [&](const char*, size_t length) {
                                   bytes += length;
                                   return true;
                                 });
    check(bytes <= kMaxUpload, "more body than the payload limit");
    res.status = complete ? 201 : 400;
  };
  handlers.list = [](const httplib::Request& req, httplib::Response& res) {
    const auto page = rad::service::jobsPageOf(req);
    if (const auto* p = std::get_if<rad::service::JobsPage>(&page))
      check(p->limit >= 1 && p->limit <= rad::service::kMaxPage, "a page size out of bounds");
    res.status = std::holds_alternative<std::string>(page) ? 400 : 200;
  };
  handlers.job = job;
  handlers.cancel = [job](const httplib::Request& req, httplib::Response& res) {
    job(req, res);
    (void)req.get_param_value("purge");
  };
  handlers.artifacts = job;
  handlers.report = job;
  handlers.artifact = [out, job](const httplib::Request& req, httplib::Response& res) {
    job(req, res);
    if (res.status != 200) return;
    const auto file = rad::service::artifactFile(out, req.matches[2]);
    if (!file) {
      res.status = 404;
      return;
    }
    const std::string& text = file->native();
    check(text.find('\0') == std::string::npos, "an artifact path with a NUL");
    check(inside(out, *file), "an artifact outside the output folder");
    std::error_code ec;
    const std::string as_read = fs::weakly_canonical(*file, ec).lexically_relative(out).generic_string();
    check(!rad::isBakeStateFile(as_read), "the bake's state served as an artifact");
    res.status = fs::is_regular_file(fs::symlink_status(*file, ec)) ? 200 : 404;
  };
  handlers.metrics = [](const httplib::Request&, httplib::Response& res) { res.status = 200; };
  rad::service::installRoutes(*server, std::move(handlers));
  return server;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const rad::fuzz::TempFolder root("http_router_fuzz");
  static const fs::path out = makeOutFolder(root.path());
  static const auto server = makeServer(out);
  const std::string answer = server->answer(std::string_view(reinterpret_cast<const char*>(data), size));
  // Whatever was sent, what comes back is HTTP (or nothing, for a request line it could not read).
  check(answer.empty() || answer.starts_with("HTTP/1.1 "), "an answer that is not HTTP");
  return 0;
}
