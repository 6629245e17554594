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
// Every other answer of 400 and above carries {"error": "..."}. Who may do what: one token, or
// named clients with their own (clients.h); the HTTP layer's limits: guarded_server.h.
#include "jobs/job_queue.h"
#include "jobs/executor.h"
#include "jobs/upload_check.h"
#include "service/clients.h"
#include "service/http_limits.h"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace httplib {
struct Request;
struct Response;
}

namespace rad::service {

class GuardedServer;
struct RouteHandlers;

struct ServiceConfig {
  std::string host = "127.0.0.1";
  int port = 0;                          // 0: any free port
  std::filesystem::path data_dir;
  std::optional<std::string> token;      // Bearer token; nothing: no authentication
  uint64_t max_upload_bytes = 1ull << 30;
  HttpLimits http;
  jobs::UploadLimits upload;
  // Named clients (clients.h); instead of `token` when set.
  std::shared_ptr<ClientRegistry> clients;
  size_t quota_jobs = 0;        // a client's queued and running jobs at most; 0: no quota
  uint64_t quota_disk_bytes = 0;  // the disk a client's jobs take at most; 0: no quota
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
  void routeSubmission(RouteHandlers& handlers);
  void routeJobs(RouteHandlers& handlers);
  void routeMetrics(RouteHandlers& handlers);
  // Who sent `req`: a client of the clients file, else (one token, or none) an admin without a name.
  std::optional<Client> clientOf(const httplib::Request& req) const;
  // The job `id` names if the request's client may see it, or a 404 sent and nullopt.
  std::optional<jobs::JobRecord> findJob(const httplib::Request& req, const std::string& id,
                                         httplib::Response& res) const;
  // A 429 sent, when the client is at one of its quotas.
  bool overQuota(const Client& client, httplib::Response& res) const;
  ServiceConfig config_;
  jobs::JobQueue& queue_;
  jobs::Executor& executor_;
  std::unique_ptr<GuardedServer> server_;
};

}  // namespace rad::service
