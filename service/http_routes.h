#pragma once
// The endpoint's routes apart from what they do: their patterns, and the reading of what a
// request's path, query and headers carry (job ids, artifact names, the list's page, the declared
// body size, the bearer token). Nothing here needs a socket or the job queue, so the libFuzzer
// target tests/fuzz/http_router_fuzz.cpp drives it through the library's own request parsing.
#include <httplib.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>

namespace rad::service {

// What each route does (http_service.cpp); installRoutes() gives each its pattern.
struct RouteHandlers {
  httplib::Server::Handler health;     // GET /healthz
  httplib::Server::HandlerWithContentReader submit;  // POST /v1/jobs
  httplib::Server::Handler list;       // GET /v1/jobs
  httplib::Server::Handler job;        // GET /v1/jobs/{id}: matches[1] is the id
  httplib::Server::Handler cancel;     // DELETE /v1/jobs/{id}
  httplib::Server::Handler artifacts;  // GET /v1/jobs/{id}/artifacts
  httplib::Server::Handler artifact;   // GET /v1/jobs/{id}/artifacts/{name}: matches[2] is the name
  httplib::Server::Handler report;     // GET /v1/jobs/{id}/report
  httplib::Server::Handler metrics;    // GET /metrics
};
void installRoutes(httplib::Server& server, RouteHandlers handlers);

constexpr size_t kDefaultPage = 50;
constexpr size_t kMaxPage = 500;
// GET /v1/jobs?limit=N&after=ID: the page asked for, or the 400's message.
struct JobsPage {
  size_t limit = kDefaultPage;
  std::string after;
};
std::variant<JobsPage, std::string> jobsPageOf(const httplib::Request& req);

// `name` without empty and "." segments ("a/./b//c" is "a/b/c"), as the file system would read
// it; ".." segments stay (and are refused by artifactFile).
std::string normalisedArtifactName(const std::string& name);

// The file under a job's output folder `out` that GET .../artifacts/{name} may serve: inside
// `out`, not the bake's own state (engine/bake.h), no NUL byte (the file system would read
// the name only up to it). Nothing otherwise; whether the file exists is the caller's check.
std::optional<std::filesystem::path> artifactFile(const std::filesystem::path& out, const std::string& name);

// The token of "Authorization: Bearer <token>", if the request has one.
std::optional<std::string> bearerToken(const httplib::Request& req);

// Whether the request declares no body size or a whole number of bytes up to `max_bytes`.
bool declaredBodyFits(const httplib::Request& req, uint64_t max_bytes);

}  // namespace rad::service
