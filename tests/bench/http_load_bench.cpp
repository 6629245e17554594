// Load on the HTTP endpoint while a bake runs: a steady 200 status requests per second for 30 s
// (--rate, --seconds), on loopback, against a real `radiosity serve` baking the classroom.
// Prints the latency percentiles; the target is p99 under 50 ms.
//
//   build/tests/bench/http_load_bench [--rate 200] [--seconds 30]
#include "tests/server_process.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  double rate = 200, seconds = 30;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--rate") rate = std::stod(argv[i + 1]);
    if (std::string(argv[i]) == "--seconds") seconds = std::stod(argv[i + 1]);
  }
  const fs::path dir = fs::temp_directory_path() / ("radiosity-http-load-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const rad::test::ServerProcess server =
      rad::test::startServer(RADIOSITY_CLI, {"--data", (dir / "data").string()}, dir / "server.log");

  httplib::Client submitter(server.url);
  const fs::path scene = fs::path(RADIOSITY_TEST_DATA) / "scenes" / "classroom.glb";
  const auto created = submitter.Post("/v1/jobs", httplib::MultipartFormDataItems{
                                                      {"scene", rad::test::readText(scene), "classroom.glb", ""},
                                                      {"spec", R"({"residual": 0.002})", "spec.json", ""}});
  if (!created || created->status != 201) {
    std::fprintf(stderr, "http_load_bench: submit failed\n");
    kill(server.pid, SIGKILL);
    return 1;
  }
  const std::string id = nlohmann::json::parse(created->body)["id"];
  const std::string status_path = "/v1/jobs/" + id;

  // Paced: four clients, each sending on its own fixed schedule, so slow answers do not lower
  // the offered rate (the latency counts from the scheduled time, as a coordinated-omission-free
  // load generator does).
  constexpr int kClients = 4;
  std::vector<double> latencies_ms;
  std::mutex mutex;
  std::atomic<int> errors{0};
  std::atomic<int> running_seen{0};
  const auto start = Clock::now();
  std::vector<std::thread> clients;
  for (int k = 0; k < kClients; ++k) {
    clients.emplace_back([&, k] {
      httplib::Client client(server.url);
      client.set_keep_alive(true);
      client.set_tcp_nodelay(true);
      const auto period = std::chrono::duration<double>(kClients / rate);
      std::vector<double> mine;
      for (int n = 0;; ++n) {
        const auto scheduled = start + std::chrono::duration_cast<Clock::duration>(period * (n + k / double(kClients)));
        if (scheduled - start > std::chrono::duration<double>(seconds)) break;
        std::this_thread::sleep_until(scheduled);
        const auto res = client.Get(status_path);
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - scheduled).count();
        if (!res || res->status != 200) ++errors;
        else if (res->body.find("\"running\"") != std::string::npos) ++running_seen;
        mine.push_back(ms);
      }
      const std::scoped_lock lock(mutex);
      latencies_ms.insert(latencies_ms.end(), mine.begin(), mine.end());
    });
  }
  for (auto& t : clients) t.join();
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  kill(server.pid, SIGTERM);
  waitpid(server.pid, nullptr, 0);
  fs::remove_all(dir);

  std::printf("http_load_bench: %zu status requests in %.1f s (offered %.0f/s) while the classroom baked\n",
              latencies_ms.size(), wall, rate);
  std::printf("  answers while the job was running  %d\n", running_seen.load());
  std::printf("  errors                             %d\n", errors.load());
  std::printf("  latency p50                        %.2f ms\n", percentile(latencies_ms, 0.50));
  std::printf("  latency p99                        %.2f ms   (target < 50 ms)\n", percentile(latencies_ms, 0.99));
  std::printf("  latency max                        %.2f ms\n", percentile(latencies_ms, 1.0));
  return errors.load() == 0 ? 0 : 1;
}
