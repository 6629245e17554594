// `radiosity view DIR`: the viewer (viewer/) and DIR's files on a loopback address, read-only.
#include "engine/core/types.h"
#include "service/commands.h"
#include "service/http_report.h"
#include "service/viewer_files.h"

#include <httplib.h>

#include <signal.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <iostream>
#include <thread>

namespace rad::cli {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kViewUsage =
    "usage: radiosity view DIR [--port N] [--host H]\n"
    "\n"
    "Serves a bake folder (radiosity bake's --out DIR, or radiosity fetch's) and a three.js\n"
    "viewer of it: the lightmapped scene from the preview's camera, an exposure slider and a\n"
    "false-colour view of the lux, the preview and the convergence plot. Open the printed URL.\n"
    "\n"
    "options:\n"
    "  --port N      the port (8000); 0 picks a free one\n"
    "  --host H      the loopback address to listen on (127.0.0.1); DIR is served without a\n"
    "                token, so only 127.0.0.0/8, ::1 and localhost are accepted\n"
    "  -h, --help    this help\n"
    "\n"
    "The first line on stdout is 'viewing DIR at http://HOST:PORT/'. SIGTERM or SIGINT stops it.\n";

constexpr std::array<std::string_view, 2> kViewFlags{"--port", "--host"};

bool isLoopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.starts_with("127.");
}

int parsePort(const std::string& text) {
  const double port = parseNumber("--port", text);
  if (port < 0 || port > 65535 || std::floor(port) != port)
    throw UsageError("--port: must be a whole number from 0 to 65535, got '" + text + "'");
  return static_cast<int>(port);
}

// The routes: "/" is the page; its scripts are under /viewer/, the report at /report and the bake's files under
// /artifacts/, where the page's relative URLs lead from "/" as from /v1/jobs/{id}/view.
void routeView(httplib::Server& server, const fs::path& viewer, const fs::path& bake) {
  const auto send = [](const fs::path& root, const std::string& name, httplib::Response& res,
                       service::ServedAs as = service::ServedAs::viewer_file) {
    if (service::sendFileInside(root, name, res, as)) return;
    res.status = 404;
    res.set_content("no file '" + name + "'\n", "text/plain");
  };
  server.Get("/", [=](const httplib::Request&, httplib::Response& res) { send(viewer, "index.html", res); });
  server.Get(R"(/viewer/(.+))", [=](const httplib::Request& req, httplib::Response& res) {
    send(viewer, req.matches[1], res);
  });
  server.Get("/report", [=](const httplib::Request&, httplib::Response& res) {
    if (auto page = service::reportPage(bake)) return service::sendReportPage(res, std::move(*page));
    res.status = 404;
    res.set_content("no report.html in " + bake.string() + "\n", "text/plain");
  });
  server.Get(R"(/artifacts/(.+))", [=](const httplib::Request& req, httplib::Response& res) {
    send(bake, req.matches[1], res, service::ServedAs::artifact);
  });
}

void requireBakeFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string() + ": no such folder");
  for (const char* name : {"report.json", "scene.glb"})
    if (!fs::is_regular_file(dir / name, ec))
      throw InputError(dir.string() + ": not a bake folder (no " + name + ")");
}

}  // namespace

int runView(std::span<const std::string> rest) {
  const ParsedArgs args = parseArgs(rest, kViewFlags);
  if (args.help) {
    std::cout << kViewUsage;
    return kOk;
  }
  if (args.positional.empty()) throw UsageError("missing the bake folder DIR");
  if (args.positional.size() > 1) throw UsageError("unexpected argument '" + args.positional[1] + "'");
  const std::string host = args.value("--host").value_or("127.0.0.1");
  if (!isLoopback(host))
    throw UsageError("--host: '" + host + "' is not a loopback address (DIR is served without a token)");
  const int port = parsePort(args.value("--port").value_or("8000"));
  const fs::path dir = fs::absolute(args.positional[0]);
  requireBakeFolder(dir);

  // Signals go to one thread that stops the server, as in `serve`.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  httplib::Server server;
  routeView(server, service::viewerFolder(), dir);
  const int bound = port == 0 ? server.bind_to_any_port(host) : (server.bind_to_port(host, port) ? port : -1);
  if (bound <= 0) throw std::runtime_error("cannot listen on " + host + ":" + std::to_string(port));
  const std::string shown = host.find(':') != std::string::npos ? "[" + host + "]" : host;
  std::cout << "viewing " << dir.string() << " at http://" << shown << ":" << bound << "/" << std::endl;

  std::thread signal_thread([&] {
    int received = 0;
    sigwait(&stop_signals, &received);
    server.stop();
  });
  server.listen_after_bind();
  kill(getpid(), SIGTERM);
  signal_thread.join();
  return kOk;
}

}  // namespace rad::cli
