#include "service/http_viewer.h"

#include "service/viewer_files.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <regex>
#include <stdexcept>
#include <string>

namespace rad::service {

namespace {
constexpr std::string_view kAssetPrefix = "/v1/viewer/";
constexpr std::string_view kConsolePage = "/v1/console";
const std::regex kViewPage(R"(/v1/jobs/[^/]+/view)");

void sendError(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(nlohmann::json{{"error", message}}.dump() + "\n", "application/json");
}

void sendViewerFile(const std::string& name, httplib::Response& res) {
  try {
    if (!sendFileInside(viewerFolder(), name, res, ServedAs::viewer_file)) sendError(res, 404, "the viewer has no file '" + name + "'");
  } catch (const std::runtime_error& e) {
    sendError(res, 500, e.what());
  }
}

}  // namespace

bool isViewerPath(std::string_view path) {
  return path == "/" || path == kConsolePage || path.starts_with(kAssetPrefix) ||
         std::regex_match(path.begin(), path.end(), kViewPage);
}

void routeViewer(httplib::Server& server) {
  // The job console; the server's root leads to it (relative, as behind a proxy's prefix).
  server.Get("/", [](const httplib::Request&, httplib::Response& res) { res.set_redirect("v1/console", 302); });
  server.Get(std::string(kConsolePage), [](const httplib::Request&, httplib::Response& res) {
    sendViewerFile("console.html", res);
  });
  server.Get(R"(/v1/jobs/([^/]+)/view)", [](const httplib::Request&, httplib::Response& res) {
    sendViewerFile("index.html", res);
  });
  server.Get(R"(/v1/viewer/(.+))", [](const httplib::Request& req, httplib::Response& res) {
    sendViewerFile(req.matches[1], res);
  });
}

}  // namespace rad::service
