#include "service/http_service.h"

#include "engine/bake.h"
#include "engine/core/types.h"
#include "jobs/job_spec.h"
#include "jobs/log.h"
#include "jobs/upload_check.h"
#include "service/connection_stream.h"
#include "service/content_types.h"
#include "service/guarded_server.h"
#include "service/http_report.h"
#include "service/http_routes.h"
#include "service/http_viewer.h"
#include "service/retention.h"
#include "service/upload_receiver.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

namespace rad::service {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void sendJson(httplib::Response& res, int status, const json& body) {
  res.status = status;
  // Messages quote what clients sent; bytes that are not UTF-8 must not make the answer throw.
  res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace) + "\n", "application/json");
}

void sendError(httplib::Response& res, int status, const std::string& message) {
  sendJson(res, status, {{"error", message}});
}

bool tokensEqual(std::string_view a, std::string_view b) {
  // Constant time in the length of the expected token, so timing does not reveal a prefix.
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < b.size(); ++i) diff |= static_cast<unsigned char>((i < a.size() ? a[i] : 0) ^ b[i]);
  return diff == 0;
}

json artifactList(const fs::path& out) {
  json list = json::array();
  std::error_code ec;
  if (!fs::is_directory(out, ec)) return list;
  std::vector<std::pair<std::string, uintmax_t>> files;
  for (auto it = fs::recursive_directory_iterator(out, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file() || it->is_symlink()) continue;
    const std::string name = fs::relative(it->path(), out).generic_string();
    if (name.ends_with(".tmp") || isBakeStateFile(name)) continue;
    files.emplace_back(name, it->file_size());
  }
  std::sort(files.begin(), files.end());
  for (const auto& [name, bytes] : files) list.push_back({{"name", name}, {"bytes", bytes}});
  return list;
}

std::string prometheusNumber(double value) {
  std::ostringstream out;
  out.precision(9);
  out << value;
  return out.str();
}

}  // namespace

HttpService::HttpService(ServiceConfig config, jobs::JobQueue& queue, jobs::Executor& executor)
    : config_(std::move(config)), queue_(queue), executor_(executor), server_(std::make_unique<GuardedServer>(config_.http)) {
  server_->set_payload_max_length(config_.max_upload_bytes);
  // Small JSON answers written as header and body: without this, Nagle and delayed ACKs hold
  // each keep-alive answer for up to 40 ms.
  server_->set_tcp_nodelay(true);
  routes();
}

HttpService::~HttpService() { stop(); }

int HttpService::bind() {
  const int port = config_.port == 0 ? server_->bind_to_any_port(config_.host)
                                     : (server_->bind_to_port(config_.host, config_.port) ? config_.port : -1);
  if (port <= 0)
    throw std::runtime_error("cannot listen on " + config_.host + ":" + std::to_string(config_.port));
  server_->widenBacklog();
  return port;
}

void HttpService::serve() { server_->listen_after_bind(); }

void HttpService::stop() {
  if (server_) server_->stop();
}

void HttpService::routes() {
  installHandlers();
  RouteHandlers handlers;
  routeSubmission(handlers);
  routeJobs(handlers);
  routeMetrics(handlers);
  installRoutes(*server_, std::move(handlers));
  routeViewer(*server_);
}

// What runs around every route: the upload limit before the body is read, the JSON errors, the log.
void HttpService::installHandlers() {
  httplib::Server& s = *server_;
  s.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    // Before the body is read: httplib would otherwise read (and drop) a declared 2 TB body.
    if (!declaredBodyFits(req, config_.max_upload_bytes)) {
      res.set_header("Connection", "close");
      sendError(res, 413, "the request body (" + req.get_header_value("Content-Length") +
                              " bytes) is larger than the server accepts (" + std::to_string(config_.max_upload_bytes) +
                              " bytes, --max-upload)");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.path == "/healthz" || isViewerPath(req.path)) return httplib::Server::HandlerResponse::Unhandled;
    const auto client = clientOf(req);
    if (!client) {
      res.set_header("WWW-Authenticate", "Bearer");
      sendError(res, 401, "missing or wrong bearer token (Authorization: Bearer <token>)");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  s.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (const std::string& slow = readFailureOnThisThread(); !slow.empty()) {
      res.set_header("Connection", "close");
      return sendError(res, 408, slow);
    }
    if (!res.body.empty()) return;
    const std::string what = res.status == 404 ? "no such resource: " + req.method + " " + req.path
                             : res.status == 413 ? "the request body is larger than the server accepts (--max-upload)"
                             : res.status == 400 ? "bad request (malformed or truncated body)"
                                                 : "request failed";
    sendError(res, res.status, what);
  });

  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "internal error";
    try {
      std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what += std::string(": ") + e.what();
    } catch (...) {
    }
    jobs::logEvent("http_error", {{"message", what}}, jobs::LogLevel::error);
    sendError(res, 500, what);
  });

  s.set_logger([](const httplib::Request& req, const httplib::Response& res) {
    nlohmann::json fields = {{"method", req.method}, {"path", req.path}, {"status", res.status},
                             {"remote", req.remote_addr}};
    if (req.path.starts_with("/v1/jobs/") && req.path.size() >= 41) fields["job"] = req.path.substr(9, 32);
    if (req.path != "/healthz" && req.path != "/metrics") jobs::logEvent("http_request", fields);
  });
}

// GET /healthz and POST /v1/jobs.
void HttpService::routeSubmission(RouteHandlers& h) {
  h.health = [](const httplib::Request&, httplib::Response& res) { sendJson(res, 200, {{"status", "ok"}}); };

  h.submit = [this](const httplib::Request& req, httplib::Response& res, const httplib::ContentReader& reader) {
    if (!req.is_multipart_form_data())
      return sendError(res, 415, "expected Content-Type multipart/form-data with a part 'scene' (.gltf or .glb)");
    const auto client = clientOf(req);
    if (!client) return sendError(res, 401, "the client is no longer in the clients file");
    // A retried submission (its key known) is answered with its job, quota or not.
    const std::string key = req.get_header_value("Idempotency-Key");
    if (const auto known = key.empty() ? std::nullopt : queue_.byIdempotencyKey(client->name, key))
      return sendJson(res, 200, {{"id", known->id}, {"state", jobs::stateName(known->state)}});
    if (overQuota(*client, res)) return;
    UploadReceiver upload(config_.data_dir / "uploads" / jobs::newJobId(), config_.max_upload_bytes);
    if (const auto refusal = upload.receive(reader, config_.upload)) return sendError(res, refusal->status, refusal->message);
    const jobs::JobLimits limits = upload.limits();

    const std::string id = jobs::newJobId();
    const jobs::JobFolder folder = jobs::jobFolder(config_.data_dir, id);
    fs::create_directories(folder.root);
    fs::rename(upload.folder(), folder.input());
    upload.keep();
    const auto created =
        queue_.create({id, *upload.scene(), key, limits, client->name});
    if (!created.created) {
      std::error_code ec;
      fs::remove_all(folder.root, ec);
      return sendJson(res, 200, {{"id", created.job.id}, {"state", jobs::stateName(created.job.state)}});
    }
    executor_.notify();
    jobs::logEvent("job_submitted", {{"job", id}, {"scene", *upload.scene()}});
    res.set_header("Location", "/v1/jobs/" + id);
    sendJson(res, 201, {{"id", id}, {"state", "queued"}});
  };
}

std::optional<Client> HttpService::clientOf(const httplib::Request& req) const {
  const std::optional<std::string> token = bearerToken(req);
  if (config_.clients) return token ? config_.clients->find(*token) : std::nullopt;
  if (config_.token && !(token && tokensEqual(*token, *config_.token))) return std::nullopt;
  return Client{"", Role::admin};
}

std::optional<jobs::JobRecord> HttpService::findJob(const httplib::Request& req, const std::string& id,
                                                    httplib::Response& res) const {
  auto job = jobs::isJobId(id) ? queue_.get(id) : std::nullopt;
  const auto client = clientOf(req);
  // Another client's job is not there for this one: the same answer as an unknown id.
  if (job && !(client && (client->role == Role::admin || client->name == job->client))) job.reset();
  if (!job) sendError(res, 404, "no job '" + id + "'");
  return job;
}

bool HttpService::overQuota(const Client& client, httplib::Response& res) const {
  const auto refuse = [&](const std::string& what) {
    res.set_header("Retry-After", "30");
    sendError(res, 429, "client '" + client.name + "' " + what);
    return true;
  };
  if (config_.quota_jobs > 0 && queue_.activeJobsOf(client.name) >= config_.quota_jobs)
    return refuse("has " + std::to_string(config_.quota_jobs) + " jobs queued or running (--quota-jobs)");
  if (config_.quota_disk_bytes > 0) {
    uint64_t bytes = 0;
    for (const auto& id : queue_.jobsOf(client.name)) bytes += jobsDiskBytes(config_.data_dir, id);
    if (bytes >= config_.quota_disk_bytes)
      return refuse("has jobs taking " + std::to_string(bytes) + " bytes, its quota is " +
                    std::to_string(config_.quota_disk_bytes) + " (--quota-disk; purge some)");
  }
  return false;
}

// The job list, one job, its cancellation, its artifacts and its report.
void HttpService::routeJobs(RouteHandlers& h) {
  h.list = [this](const httplib::Request& req, httplib::Response& res) {
    const auto page_asked = jobsPageOf(req);
    if (const auto* error = std::get_if<std::string>(&page_asked)) return sendError(res, 400, *error);
    const size_t limit = std::get<JobsPage>(page_asked).limit;
    const std::string& after = std::get<JobsPage>(page_asked).after;
    if (!after.empty() && !queue_.get(after)) return sendError(res, 400, "after: no job '" + after + "'");
    const auto client = clientOf(req);
    if (!client) return sendError(res, 401, "the client is no longer in the clients file");
    const auto page = queue_.list(limit + 1, after, client->role == Role::admin ? std::nullopt : std::optional(client->name));
    json jobs = json::array();
    for (size_t i = 0; i < std::min(limit, page.size()); ++i) jobs.push_back(jobs::toJson(page[i]));
    const json next = page.size() > limit ? json(page[limit - 1].id) : json(nullptr);
    sendJson(res, 200, {{"jobs", jobs}, {"next", next}});
  };

  h.job = [this](const httplib::Request& req, httplib::Response& res) {
    if (const auto job = findJob(req, req.matches[1], res)) sendJson(res, 200, jobs::toJson(*job));
  };

  h.cancel = [this](const httplib::Request& req, httplib::Response& res) {
    const auto job = findJob(req, req.matches[1], res);
    if (!job) return;
    if (req.get_param_value("purge") == "true") {
      if (!purgeJob(queue_, config_.data_dir, job->id))
        return sendError(res, 409, "job " + job->id + " has not ended (" + std::string(jobs::stateName(job->state)) +
                                       "): cancel it, then purge it");
      return sendJson(res, 200, {{"id", job->id}, {"purged", true}});
    }
    if (jobs::isFinal(job->state))
      return sendError(res, 409, "job " + job->id + " has already ended (" + std::string(jobs::stateName(job->state)) + ")");
    const auto after = queue_.cancel(job->id);
    jobs::logEvent("job_cancel_requested", {{"job", job->id}});
    sendJson(res, 200, jobs::toJson(*after));
  };

  // The report as a page: the artifacts' checks, its pictures inside (service/http_report.h).
  h.report = [this](const httplib::Request& req, httplib::Response& res) {
    const auto job = findJob(req, req.matches[1], res);
    if (!job) return;
    auto page = reportPage(jobs::jobFolder(config_.data_dir, job->id).out());
    if (!page)
      return sendError(res, 404, "job " + job->id + " has no report (report.html is written when its bake ends; it is " +
                                     std::string(jobs::stateName(job->state)) + ")");
    sendReportPage(res, std::move(*page));
  };

  h.artifacts = [this](const httplib::Request& req, httplib::Response& res) {
    const auto job = findJob(req, req.matches[1], res);
    if (!job) return;
    sendJson(res, 200, {{"id", job->id}, {"state", jobs::stateName(job->state)},
                        {"artifacts", artifactList(jobs::jobFolder(config_.data_dir, job->id).out())}});
  };

  h.artifact = [this](const httplib::Request& req, httplib::Response& res) {
    const auto job = findJob(req, req.matches[1], res);
    if (!job) return;
    // The name as the file system would read it, so "./resume.json" is resume.json.
    const std::string name = normalisedArtifactName(req.matches[2]);
    const fs::path out = jobs::jobFolder(config_.data_dir, job->id).out();
    const auto file = artifactFile(out, name);
    std::error_code ec;
    if (!file || !fs::is_regular_file(fs::symlink_status(*file, ec)))
      return sendError(res, 404, "job " + job->id + " has no artifact '" + name + "'");
    const uintmax_t size = fs::file_size(*file, ec);
    auto in = std::make_shared<std::ifstream>(*file, std::ios::binary);
    setArtifactHeaders(res);
    res.set_content_provider(
        static_cast<size_t>(size), artifactContentType(*file),
        [in](size_t offset, size_t length, httplib::DataSink& sink) {
          std::vector<char> chunk(std::min<size_t>(length, 1 << 16));
          in->seekg(static_cast<std::streamoff>(offset));
          in->read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
          const auto got = in->gcount();
          if (got <= 0) return false;
          return sink.write(chunk.data(), static_cast<size_t>(got));
        },
        [in](bool) {});
  };
}

// GET /metrics.
void HttpService::routeMetrics(RouteHandlers& h) {
  h.metrics = [this](const httplib::Request& req, httplib::Response& res) {
    if (const auto client = clientOf(req); !client || client->role != Role::admin)
      return sendError(res, 403, "/metrics is for admin clients");
    const auto counts = queue_.countByState();
    std::ostringstream out;
    out << "# HELP radiosity_client_jobs Jobs in the database, by client and state.\n# TYPE radiosity_client_jobs gauge\n";
    for (const auto& [key, n] : queue_.countByClientAndState())
      out << "radiosity_client_jobs{client=\"" << key.first << "\",state=\"" << jobs::stateName(key.second) << "\"} " << n
          << "\n";
    out << "# HELP radiosity_jobs Jobs in the database, by state.\n# TYPE radiosity_jobs gauge\n";
    for (const auto& [state, n] : counts) out << "radiosity_jobs{state=\"" << jobs::stateName(state) << "\"} " << n << "\n";
    out << "# HELP radiosity_queue_depth Jobs waiting for a worker.\n# TYPE radiosity_queue_depth gauge\n"
        << "radiosity_queue_depth " << counts.at(jobs::JobState::queued) << "\n";
    const jobs::ExecutorStatus executor = executor_.status();
    out << "# HELP radiosity_executor_running Bakes running now.\n# TYPE radiosity_executor_running gauge\n"
        << "radiosity_executor_running{executor=\"" << executor.name << "\"} " << executor.running << "\n"
        << "# HELP radiosity_executor_queue_depth Jobs handed to the executor's scheduler, waiting there.\n"
        << "# TYPE radiosity_executor_queue_depth gauge\n"
        << "radiosity_executor_queue_depth{executor=\"" << executor.name << "\"} " << executor.waiting << "\n";
    const auto durations = queue_.finishedDurations();
    constexpr std::array kBuckets{1.0, 5.0, 15.0, 60.0, 300.0, 900.0, 3600.0, 14400.0};
    out << "# HELP radiosity_bake_duration_seconds Wall time of the bakes that succeeded.\n"
        << "# TYPE radiosity_bake_duration_seconds histogram\n";
    for (const double bound : kBuckets)
      out << "radiosity_bake_duration_seconds_bucket{le=\"" << prometheusNumber(bound) << "\"} "
          << std::count_if(durations.begin(), durations.end(), [bound](double d) { return d <= bound; }) << "\n";
    double sum = 0;
    for (const double d : durations) sum += d;
    out << "radiosity_bake_duration_seconds_bucket{le=\"+Inf\"} " << durations.size() << "\n"
        << "radiosity_bake_duration_seconds_sum " << prometheusNumber(sum) << "\n"
        << "radiosity_bake_duration_seconds_count " << durations.size() << "\n";
    out << "# HELP radiosity_disk_bytes Bytes the job folders take.\n# TYPE radiosity_disk_bytes gauge\n"
        << "radiosity_disk_bytes " << jobsDiskBytes(config_.data_dir) << "\n";
    res.set_content(out.str(), "text/plain; version=0.0.4");
  };
}


}  // namespace rad::service
