// `radiosity serve`: the job database, the worker pool and the HTTP endpoint in one process.
#include "engine/core/types.h"
#include "jobs/job_queue.h"
#include "jobs/local_executor.h"
#include "jobs/log.h"
#include "jobs/slurm_executor.h"
#include "service/commands.h"
#include "service/http_service.h"
#include "service/retention.h"

#include <signal.h>
#include <unistd.h>

#include <array>
#include <memory>
#include <optional>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <system_error>
#include <thread>

namespace rad::cli {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kServeUsage =
    "usage: radiosity serve --data DIR [options]\n"
    "\n"
    "Runs the job service: a job database and job folders in DIR, a pool of workers that bake\n"
    "queued jobs (each bake a child process), and the HTTP endpoint (see docs/http-api.md).\n"
    "Jobs that were running when the server stopped are queued again when it starts.\n"
    "\n"
    "options:\n"
    "  --data DIR             the service's folder (created if missing)\n"
    "  --listen ADDR:PORT     where to listen (127.0.0.1:8080); port 0 picks a free one\n"
    "  --token-file F         require 'Authorization: Bearer <token>', the token being F's text;\n"
    "                         without it the server only listens on a loopback address\n"
    "  --clients-file F       named clients instead of one token: lines 'NAME ROLE SHA256' (role\n"
  "                         submit or admin, the SHA-256 of the client's token); SIGHUP re-reads it\n"
  "  --quota-jobs N         a client's jobs queued or running at most (none); more get 429\n"
  "  --quota-running N      a client's jobs running at once (none); the rest wait in the queue\n"
  "  --quota-disk SIZE      the disk a client's jobs may take (none); past it, submissions get 429\n"
  "  --executor NAME        local (a pool of worker processes, default) or slurm (each job\n"
    "                         an sbatch job; DIR must be on a filesystem the nodes share)\n"
    "  --workers N            local: bakes run at once (1)\n"
    "  --slurm-partition P    slurm: the partition (the cluster's default)\n"
    "  --slurm-option OPT     slurm: one more sbatch option, e.g. --slurm-option=--qos=bake\n"
    "  --max-upload SIZE      largest accepted upload, e.g. 512MiB (1GiB); larger gets 413\n"
    "  --job-time-limit S     wall-time limit of a job, seconds (86400): the ceiling of a spec's\n"
    "                         limits.wall_s, and the limit of a job whose spec sets none\n"
    "  --job-memory-limit SIZE  peak resident memory of a job, e.g. 4GiB (half this machine's\n"
    "                         memory): the ceiling of a spec's limits.memory_mib, and its default\n"
  "  --retention S          remove an ended job's data this many seconds after it ended (never)\n"
  "  --max-scene-json SIZE  largest glTF JSON (a .gltf, a .glb's JSON chunk) accepted (8MiB)\n"
  "  --max-accessor-elements N  largest count of a glTF accessor accepted (33554432)\n"
  "  --max-header-bytes SIZE  largest request line and headers together (64KiB); more gets 431\n"
  "  --max-headers N        most header lines in a request (100); more gets 431\n"
  "  --header-timeout S     time from a request's first byte to the end of its headers (10);\n"
  "                         then 408 and the connection is closed\n"
  "  --min-body-rate SIZE   bytes a second a request body must average (16KiB) after a grace\n"
  "                         of --header-timeout; a slower one gets 408\n"
  "  --max-connections N    connections open at once (512); more get 503\n"
  "  --max-connections-per-client N  connections open at once from one address (32); more get 429\n"
    "  -h, --help             this help\n"
    "\n"
    "The first line on stdout is 'listening on http://ADDR:PORT'. SIGTERM or SIGINT stops it.\n";

constexpr std::array<std::string_view, 23> kServeFlags{
    "--data",           "--listen",           "--token-file",      "--workers",        "--max-upload",
    "--job-time-limit", "--job-memory-limit", "--executor",        "--slurm-partition", "--slurm-option",
    "--max-header-bytes", "--max-headers",    "--header-timeout",  "--min-body-rate",  "--max-connections",
    "--max-connections-per-client", "--max-scene-json", "--max-accessor-elements", "--retention",
    "--clients-file", "--quota-jobs", "--quota-disk", "--quota-running"};

std::pair<std::string, int> parseListen(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) throw UsageError("--listen: expected ADDR:PORT, got '" + text + "'");
  const double port = parseNumber("--listen", text.substr(colon + 1));
  if (port < 0 || port > 65535 || std::floor(port) != port)
    throw UsageError("--listen: port must be a whole number from 0 to 65535, got '" + text.substr(colon + 1) + "'");
  return {text.substr(0, colon), static_cast<int>(port)};
}

uint64_t halfThePhysicalMemory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<uint64_t>(pages) * static_cast<uint64_t>(page) / 2 : 4ull << 30;
}

size_t parseCount(std::string_view flag, const std::string& text, double most = 1e6) {
  const double n = parseNumber(flag, text);
  if (n < 1 || n > most || std::floor(n) != n)
    throw UsageError(std::string(flag) + ": must be a whole number from 1 to " + std::to_string(static_cast<long long>(most)) +
                     ", got '" + text + "'");
  return static_cast<size_t>(n);
}

double parsePositive(std::string_view flag, const std::string& text) {
  const double x = parseNumber(flag, text);
  if (!(x > 0) || x > 1e9) throw UsageError(std::string(flag) + ": must be a positive number, got '" + text + "'");
  return x;
}

// The HTTP layer's limits (service/http_limits.h) from the command line.
service::HttpLimits httpLimits(const ParsedArgs& args) {
  service::HttpLimits limits;
  if (const auto t = args.value("--max-header-bytes")) limits.max_header_bytes = parseSize("--max-header-bytes", *t);
  if (limits.max_header_bytes < 1024) throw UsageError("--max-header-bytes: must be at least 1KiB");
  if (const auto t = args.value("--max-headers")) limits.max_headers = parseCount("--max-headers", *t);
  if (const auto t = args.value("--header-timeout")) limits.header_timeout_s = parsePositive("--header-timeout", *t);
  if (const auto t = args.value("--min-body-rate"))
    limits.min_body_rate = static_cast<double>(parseSize("--min-body-rate", *t));
  if (!(limits.min_body_rate > 0)) throw UsageError("--min-body-rate: must be positive");
  if (const auto t = args.value("--max-connections")) limits.max_connections = parseCount("--max-connections", *t);
  if (const auto t = args.value("--max-connections-per-client"))
    limits.max_connections_per_client = parseCount("--max-connections-per-client", *t);
  return limits;
}

// The server's job limits: every job's ceiling, and its limit where its spec sets none.
jobs::JobLimits jobLimits(const ParsedArgs& args) {
  constexpr double kDefaultWallSeconds = 24 * 3600;
  jobs::JobLimits limits{kDefaultWallSeconds, halfThePhysicalMemory()};
  if (const auto text = args.value("--job-time-limit")) limits.wall_s = parsePositive("--job-time-limit", *text);
  if (const auto text = args.value("--job-memory-limit")) limits.memory_bytes = parseSize("--job-memory-limit", *text);
  if (limits.memory_bytes == 0) throw UsageError("--job-memory-limit: must be positive");
  return limits;
}

void reloadClients(const service::ServiceConfig& config) {
  if (!config.clients) return;
  try {
    config.clients->reload();
    jobs::logEvent("clients_reloaded", {{"clients", config.clients->size()}});
  } catch (const std::exception& e) {
    jobs::logEvent("clients_not_reloaded", {{"message", e.what()}}, jobs::LogLevel::error);
  }
}

bool isLoopback(const std::string& host) { return host == "127.0.0.1" || host == "localhost" || host == "::1"; }

std::string readServerToken(const fs::path& file) {
  std::string token = readTokenFile(file);
  if (token.size() < 16) throw InputError(file.string() + ": the token must have at least 16 characters");
  return token;
}

// The workers bake with the `radiosity` beside this program (radiosity-http), which does not
// load the HTTP and TLS libraries; this program itself when there is none.
fs::path bakeExecutable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the radiosity executable (/proc/self/exe)");
  const fs::path lean = self.parent_path() / "radiosity";
  return fs::is_regular_file(lean, ec) ? lean : self;
}

// Staging folders of uploads that a previous server did not finish receiving.
void removeStaleUploads(const fs::path& data_dir) {
  std::error_code ec;
  fs::remove_all(data_dir / "uploads", ec);
  fs::create_directories(data_dir / "uploads");
  fs::create_directories(data_dir / "jobs");
}

}  // namespace

int runServe(std::span<const std::string> rest) {
  const ParsedArgs args = parseArgs(rest, kServeFlags);
  if (args.help) {
    std::cout << kServeUsage;
    return kOk;
  }
  if (!args.positional.empty()) throw UsageError("unexpected argument '" + args.positional[0] + "'");
  const auto data = args.value("--data");
  if (!data || data->empty()) throw UsageError("missing --data DIR");
  const auto [host, port] = parseListen(args.value("--listen").value_or("127.0.0.1:8080"));
  const double workers = parseNumber("--workers", args.value("--workers").value_or("1"));
  if (workers < 1 || workers > 256 || std::floor(workers) != workers)
    throw UsageError("--workers: must be a whole number from 1 to 256");

  service::ServiceConfig config;
  config.host = host;
  config.port = port;
  config.data_dir = fs::absolute(*data);
  if (const auto text = args.value("--max-upload")) config.max_upload_bytes = parseSize("--max-upload", *text);
  config.http = httpLimits(args);
  std::optional<double> retention_s;
  if (const auto text = args.value("--retention")) retention_s = parsePositive("--retention", *text);
  if (const auto t = args.value("--max-scene-json")) config.upload.max_json_bytes = parseSize("--max-scene-json", *t);
  if (const auto t = args.value("--max-accessor-elements"))
    config.upload.max_accessor_elements = parseCount("--max-accessor-elements", *t, 1e9);
  if (config.upload.max_json_bytes < 1024) throw UsageError("--max-scene-json: must be at least 1KiB");
  if (args.value("--token-file") && args.value("--clients-file"))
    throw UsageError("--token-file and --clients-file: give one of them");
  if (const auto token_file = args.value("--token-file")) config.token = readServerToken(*token_file);
  else if (const auto clients = args.value("--clients-file"))
    config.clients = std::make_shared<service::ClientRegistry>(fs::absolute(*clients));
  else if (!isLoopback(host))
    throw UsageError("--token-file or --clients-file is required to listen on " + host +
                     " (only loopback may go without)");
  if (const auto t = args.value("--quota-jobs")) config.quota_jobs = parseCount("--quota-jobs", *t);
  if (const auto t = args.value("--quota-disk")) config.quota_disk_bytes = parseSize("--quota-disk", *t);

  jobs::ExecutorConfig runner_config;
  runner_config.data_dir = config.data_dir;
  runner_config.bake_program = bakeExecutable();
  runner_config.workers = static_cast<int>(workers);
  runner_config.limits = jobLimits(args);
  if (const auto t = args.value("--quota-running")) runner_config.max_running_per_client = parseCount("--quota-running", *t);

  fs::create_directories(config.data_dir);
  removeStaleUploads(config.data_dir);

  // Signals go to one thread that stops the server; every other thread (and so every worker
  // and connection thread) has them blocked.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGHUP);  // re-reads the clients file
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  jobs::JobQueue queue(config.data_dir / "jobs.sqlite");
  const std::string executor_name = args.value("--executor").value_or("local");
  std::unique_ptr<jobs::Executor> executor;
  if (executor_name == "local") {
    executor = std::make_unique<jobs::LocalExecutor>(queue, runner_config);
  } else if (executor_name == "slurm") {
    jobs::SlurmConfig slurm;
    slurm.partition = args.value("--slurm-partition").value_or("");
    slurm.extra_sbatch = args.valuesOf("--slurm-option");
    executor = std::make_unique<jobs::SlurmExecutor>(queue, runner_config, slurm);
  } else {
    throw UsageError("--executor: '" + executor_name + "' is not available (available: local, slurm)");
  }
  jobs::Executor& runner = *executor;
  service::HttpService http(config, queue, runner);
  const int bound = http.bind();
  runner.start();
  std::optional<service::RetentionSweeper> retention;
  if (retention_s) retention.emplace(queue, config.data_dir, *retention_s);
  std::cout << "listening on http://" << host << ":" << bound << std::endl;
  jobs::logEvent("server_started", {{"listen", host + ":" + std::to_string(bound)}, {"data", config.data_dir.string()},
                                    {"executor", runner.status().name}, {"authentication", config.token || config.clients}});

  std::thread signal_thread([&] {
    int received = 0;
    while (sigwait(&stop_signals, &received) == 0 && received == SIGHUP) reloadClients(config);
    http.stop();
  });
  http.serve();
  // serve() also returns when the socket fails; wake the signal thread so it can be joined.
  kill(getpid(), SIGTERM);
  signal_thread.join();
  runner.stop();
  jobs::logEvent("server_stopped");
  return kOk;
}

}  // namespace rad::cli
