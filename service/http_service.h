#pragma once
// The HTTP endpoint (cpp-httplib), JSON everywhere:
//   POST   /v1/jobs                       multipart: scene, file..., spec → 201 {"id": ...}
//   GET    /v1/jobs?limit=N&after=ID      {"jobs": [...], "next": ID | null}
//   GET    /v1/jobs/{id}                  state and progress
//   GET    /v1/jobs/{id}/artifacts        {"artifacts": [{"name", "bytes"}]}
//   GET    /v1/jobs/{id}/artifacts/{name} the file
//   DELETE /v1/jobs/{id}                  cancel; ?purge=true: remove an ended job's data
//   GET    /healthz                       {"status": "ok"} (no token needed)
//   GET    /metrics                       Prometheus text
// Every other answer of 400 and above carries {"error": "..."}.
#include "jobs/job_queue.h"
#include "jobs/executor.h"
#include "jobs/upload_check.h"
#include "service/http_limits.h"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace httplib {
struct Response;
}

namespace rad::service {

class GuardedServer;

struct ServiceConfig {
  std::string host = "127.0.0.1";
  int port = 0;                          // 0: any free port
  std::filesystem::path data_dir;
  std::optional<std::string> token;      // Bearer token; nothing: no authentication
  uint64_t max_upload_bytes = 1ull << 30;
  HttpLimits http;
  jobs::UploadLimits upload;
};

class HttpService {
 public:
  HttpService(ServiceConfig config, jobs::JobQueue& queue, jobs::Executor& executor);
  ~HttpService();
  HttpService(const HttpService&) = delete;
  HttpService& operator=(const HttpService&) = delete;

  // Binds the socket; returns the port. Throws std::runtime_error when it cannot.
  int bind();
  // Serves until stop(); call after bind().
  void serve();
  void stop();

 private:
  void routes();
  void installHandlers();
  void routeSubmission();
  void routeJobs();
  void routeMetrics();
  // The job `id` names, or a 404 sent and nullopt.
  std::optional<jobs::JobRecord> findJob(const std::string& id, httplib::Response& res) const;
  ServiceConfig config_;
  jobs::JobQueue& queue_;
  jobs::Executor& executor_;
  std::unique_ptr<GuardedServer> server_;
};

}  // namespace rad::service
