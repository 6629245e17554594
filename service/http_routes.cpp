#include "service/http_routes.h"

#include "engine/bake.h"
#include "jobs/job_spec.h"

#include <cstdlib>

namespace rad::service {

void installRoutes(httplib::Server& server, RouteHandlers handlers) {
  server.Get("/healthz", std::move(handlers.health));
  server.Post("/v1/jobs", std::move(handlers.submit));
  server.Get("/v1/jobs", std::move(handlers.list));
  server.Get(R"(/v1/jobs/([^/]+))", std::move(handlers.job));
  server.Delete(R"(/v1/jobs/([^/]+))", std::move(handlers.cancel));
  server.Get(R"(/v1/jobs/([^/]+)/report)", std::move(handlers.report));
  server.Get(R"(/v1/jobs/([^/]+)/artifacts)", std::move(handlers.artifacts));
  server.Get(R"(/v1/jobs/([^/]+)/artifacts/(.+))", std::move(handlers.artifact));
  server.Get("/metrics", std::move(handlers.metrics));
}

std::variant<JobsPage, std::string> jobsPageOf(const httplib::Request& req) {
  JobsPage page;
  if (req.has_param("limit")) {
    const std::string text = req.get_param_value("limit");
    char* end = nullptr;
    const long value = std::strtol(text.c_str(), &end, 10);
    // A NUL inside the text would end strtol's reading early: the whole text must be read.
    if (text.empty() || end != text.c_str() + text.size() || value < 1 || static_cast<size_t>(value) > kMaxPage)
      return "limit: expected a whole number from 1 to " + std::to_string(kMaxPage);
    page.limit = static_cast<size_t>(value);
  }
  page.after = req.get_param_value("after");
  return page;
}

std::string normalisedArtifactName(const std::string& name) {
  std::string out;
  for (size_t start = 0; start <= name.size();) {
    const size_t end = std::min(name.find('/', start), name.size());
    const std::string segment = name.substr(start, end - start);
    if (!segment.empty() && segment != ".") out += (out.empty() ? "" : "/") + segment;
    start = end + 1;
  }
  return out;
}

std::optional<std::filesystem::path> artifactFile(const std::filesystem::path& out, const std::string& name) {
  const std::string normalised = normalisedArtifactName(name);
  if (normalised.empty() || normalised.find('\0') != std::string::npos || isBakeStateFile(normalised))
    return std::nullopt;
  return jobs::resolveInside(out, normalised);
}

std::optional<std::string> bearerToken(const httplib::Request& req) {
  const std::string header = req.get_header_value("Authorization");
  if (!header.starts_with("Bearer ")) return std::nullopt;
  return header.substr(7);
}

bool declaredBodyFits(const httplib::Request& req, uint64_t max_bytes) {
  if (!req.has_header("Content-Length")) return true;
  const std::string length = req.get_header_value("Content-Length");
  char* end = nullptr;
  const unsigned long long bytes = std::strtoull(length.c_str(), &end, 10);
  return end != length.c_str() && end == length.c_str() + length.size() && bytes <= max_bytes;
}

}  // namespace rad::service
