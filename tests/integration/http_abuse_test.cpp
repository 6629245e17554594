// The HTTP layer under abuse, on loopback: slow clients, huge heads, slow bodies, many
// connections from one address. Each test is bounded in time, and the clients mostly sleep.
#include "tests/server_process.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace rad {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// `radiosity serve` with `args`, killed at the end of the test.
class Server {
 public:
  Server(const std::string& name, const std::vector<std::string>& args) {
    const fs::path dir = test::freshTempDir(name);
    data_ = dir / "data";
    std::vector<std::string> all{"--data", data_.string()};
    all.insert(all.end(), args.begin(), args.end());
    log_ = dir / "server.log";
    const test::ServerProcess started = test::startServer(test::cliPath().string(), all, log_);
    pid_ = started.pid;
    port_ = std::stoi(started.url.substr(started.url.rfind(':') + 1));
  }
  ~Server() {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  std::string log() const { return test::readText(log_); }
  const fs::path& data() const { return data_; }

 private:
  fs::path data_;
  pid_t pid_ = -1;
  int port_ = 0;
  fs::path log_;
};

// A client socket from `source` (any 127.x.y.z is this machine) to the server; -1 on failure.
int connectFrom(const Server& server, const char* source) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in from{};
  from.sin_family = AF_INET;
  ::inet_pton(AF_INET, source, &from.sin_addr);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(server.port()));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0 ||
      ::connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0) {
    ::close(fd);
    return -1;
  }
  timeval timeout{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
  return fd;
}

bool sendAll(int fd, const std::string& bytes) {
  for (size_t sent = 0; sent < bytes.size();) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<size_t>(n);
  }
  return true;
}

// Everything the server sends until it closes (or 10 s pass).
std::string readAll(int fd) {
  std::string answer;
  char buffer[4096];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;) answer.append(buffer, static_cast<size_t>(n));
  return answer;
}

// One request on its own connection; the whole answer.
std::string roundTrip(const Server& server, const std::string& request, const char* source = "127.0.0.1") {
  const int fd = connectFrom(server, source);
  if (fd < 0) return "";
  std::string answer = sendAll(fd, request) ? readAll(fd) : "";
  ::close(fd);
  return answer;
}

int statusOf(const std::string& answer) { return answer.size() > 12 ? std::stoi(answer.substr(9, 3)) : 0; }

std::string errorOf(const std::string& answer) {
  const auto body = answer.find("\r\n\r\n");
  if (body == std::string::npos) return "";
  const auto json = nlohmann::json::parse(answer.substr(body + 4), nullptr, false);
  return json.is_object() ? json.value("error", "") : "";
}

constexpr const char* kHealthz = "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";

// VmRSS, or with `peak` VmHWM, of a process.
uint64_t residentBytes(pid_t pid, bool peak = false) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  const std::string key = peak ? "VmHWM:" : "VmRSS:";
  for (std::string line; std::getline(in, line);)
    if (line.starts_with(key)) return std::stoull(line.substr(6)) * 1024;
  return 0;
}

bool stillOpen(int fd) {
  pollfd p{fd, POLLIN, 0};
  return ::poll(&p, 1, 0) == 0;  // readable would mean an answer or the server's close
}

TEST(HttpAbuse, FiftySlowClientsDoNotStarveHealthz) {
  // The slow clients come from 127.0.0.2 and are all let in (64 per address) and kept for the
  // whole 20 s (header timeout 30 s): /healthz must still answer promptly beside them.
  Server server("abuse_slow", {"--max-connections-per-client", "64", "--header-timeout", "30"});
  std::vector<int> slow;
  const auto connecting = Clock::now();
  for (int i = 0; i < 50; ++i) {
    const int fd = connectFrom(server, "127.0.0.2");
    ASSERT_GE(fd, 0);
    ASSERT_TRUE(sendAll(fd, "GET /healthz HTTP/1.1\r\n"));
    slow.push_back(fd);
  }
  // A listen backlog of 5 (the library's) drops a burst's SYNs: a second's retry each.
  const double connect_s = std::chrono::duration<double>(Clock::now() - connecting).count();
  EXPECT_LT(connect_s, 1.0);
  std::vector<double> latencies;
  const auto end = Clock::now() + 20s;
  auto next_line = Clock::now();
  while (Clock::now() < end) {
    if (Clock::now() >= next_line) {  // one header line every 3 s on each slow connection
      for (const int fd : slow) sendAll(fd, "X-Slow: 1\r\n");
      next_line += 3s;
    }
    const auto start = Clock::now();
    const std::string answer = roundTrip(server, kHealthz);
    latencies.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    EXPECT_EQ(statusOf(answer), 200) << answer;
    std::this_thread::sleep_for(50ms);
  }
  const size_t open = static_cast<size_t>(std::count_if(slow.begin(), slow.end(), stillOpen));
  for (const int fd : slow) ::close(fd);
  std::sort(latencies.begin(), latencies.end());
  const double p99 = latencies[latencies.size() * 99 / 100];
  std::cout << "healthz probes: " << latencies.size() << ", p50 " << latencies[latencies.size() / 2] * 1e3
            << " ms, p99 " << p99 * 1e3 << " ms, max " << latencies.back() * 1e3 << " ms; slow connections still open: "
            << open << "/50; the 50 connected in " << connect_s << " s\n";
  EXPECT_LT(p99, 0.5);
  EXPECT_EQ(open, 50u) << "the slow clients were cut off, so this did not test concurrency";
}

TEST(HttpAbuse, ConnectionsPerAddressAreLimited) {
  Server server("abuse_per_address", {"--max-connections-per-client", "4"});
  std::vector<int> held;
  for (int i = 0; i < 4; ++i) {
    held.push_back(connectFrom(server, "127.0.0.2"));
    ASSERT_TRUE(sendAll(held.back(), "GET /healthz HTTP/1.1\r\n"));
  }
  std::this_thread::sleep_for(200ms);  // the server has taken the four
  const std::string refused = roundTrip(server, kHealthz, "127.0.0.2");
  EXPECT_EQ(statusOf(refused), 429) << refused;
  EXPECT_NE(refused.find("Retry-After: 1"), std::string::npos) << refused;
  EXPECT_NE(errorOf(refused).find("--max-connections-per-client"), std::string::npos) << refused;
  EXPECT_EQ(statusOf(roundTrip(server, kHealthz, "127.0.0.3")), 200) << "another address was refused too";
  for (const int fd : held) ::close(fd);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(statusOf(roundTrip(server, kHealthz, "127.0.0.2")), 200) << "closed connections were not released";
}

TEST(HttpAbuse, HugeHeadersGet431WithoutGrowingTheServer) {
  Server server("abuse_headers", {});
  ASSERT_EQ(statusOf(roundTrip(server, kHealthz)), 200);
  const uint64_t before = residentBytes(server.pid());

  // 25,000 header lines of 8 kB (191 MiB), streamed: the server answers and closes early.
  const int fd = connectFrom(server, "127.0.0.1");
  ASSERT_GE(fd, 0);
  const std::string line = "X-Big: " + std::string(8000, 'a') + "\r\n";
  size_t sent_lines = 0;
  bool open = sendAll(fd, "GET /healthz HTTP/1.1\r\nHost: x\r\n");
  for (; open && sent_lines < 25000; ++sent_lines) open = sendAll(fd, line);
  const std::string answer = readAll(fd);
  ::close(fd);
  const uint64_t after = residentBytes(server.pid());
  std::cout << "header lines sent before the server closed: " << sent_lines << "; answer: "
            << answer.substr(0, answer.find('\r')) << "; RSS " << before / 1048576.0 << " -> " << after / 1048576.0
            << " MiB\n";
  EXPECT_LT(sent_lines, 25000u) << "the server read the whole 191 MiB";
  EXPECT_TRUE(answer.empty() || statusOf(answer) == 431) << answer.substr(0, 200);
  EXPECT_LT(after, before + 20 * 1048576) << before << " -> " << after;

  // Small enough to arrive whole: the 431 and its JSON reason are seen.
  std::string many = "GET /healthz HTTP/1.1\r\n";
  for (int i = 0; i < 150; ++i) many += "X-" + std::to_string(i) + ": 1\r\n";
  const std::string too_many = roundTrip(server, many + "\r\n");
  EXPECT_EQ(statusOf(too_many), 431) << too_many;
  EXPECT_NE(errorOf(too_many).find("more than 100 header lines"), std::string::npos) << too_many;
  std::string big = "GET /healthz HTTP/1.1\r\n";
  for (int i = 0; i < 10; ++i) big += "X-" + std::to_string(i) + ": " + std::string(7000, 'a') + "\r\n";
  const std::string too_large = roundTrip(server, big + "\r\n");
  EXPECT_EQ(statusOf(too_large), 431) << too_large;
  EXPECT_NE(errorOf(too_large).find("larger than 65536 bytes"), std::string::npos) << too_large;
  EXPECT_EQ(statusOf(roundTrip(server, kHealthz)), 200);
}

TEST(HttpAbuse, SlowHeadsAndBodiesAreCutOff) {
  Server server("abuse_deadlines", {"--header-timeout", "2", "--min-body-rate", "1KiB"});
  // One header line every 0.5 s: the deadline, not the gap between bytes, ends it.
  const auto start = Clock::now();
  int fd = connectFrom(server, "127.0.0.1");
  ASSERT_TRUE(sendAll(fd, "GET /healthz HTTP/1.1\r\n"));
  std::string answer;
  for (int i = 0; i < 20 && stillOpen(fd); ++i) {
    sendAll(fd, "X-Slow: 1\r\n");
    std::this_thread::sleep_for(500ms);
  }
  answer = readAll(fd);
  ::close(fd);
  const double head_s = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_EQ(statusOf(answer), 408) << answer;
  EXPECT_NE(errorOf(answer).find("--header-timeout"), std::string::npos) << answer;
  EXPECT_LT(head_s, 4.0);

  // A body at 100 bytes/s against 1 KiB/s: cut off after the 2 s grace plus its bytes' share.
  const auto body_start = Clock::now();
  fd = connectFrom(server, "127.0.0.1");
  ASSERT_TRUE(sendAll(fd, "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: multipart/form-data; boundary=B\r\n"
                          "Content-Length: 100000\r\n\r\n--B\r\nContent-Disposition: form-data; name=\"scene\"; "
                          "filename=\"a.gltf\"\r\n\r\n"));
  for (int i = 0; i < 100 && stillOpen(fd); ++i) {
    sendAll(fd, std::string(10, ' '));
    std::this_thread::sleep_for(100ms);
  }
  answer = readAll(fd);
  ::close(fd);
  const double body_s = std::chrono::duration<double>(Clock::now() - body_start).count();
  EXPECT_EQ(statusOf(answer), 408) << answer;
  EXPECT_NE(errorOf(answer).find("--min-body-rate"), std::string::npos) << answer;
  EXPECT_LT(body_s, 5.0);
  EXPECT_EQ(statusOf(roundTrip(server, kHealthz)), 200);
}

// Submits the Cornell box with `spec` and waits (at most 60 s) for the job to end; its status.
nlohmann::json bakeToTheEnd(const Server& server, const std::string& spec) {
  httplib::Client client("127.0.0.1", server.port());
  const httplib::MultipartFormDataItems items{
      {"scene", test::readText(test::sourceDir() / "examples" / "cornell_box.gltf"), "cornell_box.gltf", "model/gltf+json"},
      {"spec", spec, "spec.json", "application/json"}};
  const auto created = client.Post("/v1/jobs", items);
  if (!created || created->status != 201) return {{"error", created ? created->body : "no answer"}};
  const std::string id = nlohmann::json::parse(created->body)["id"];
  nlohmann::json job;
  for (const auto end = Clock::now() + 60s; Clock::now() < end; std::this_thread::sleep_for(100ms)) {
    const auto res = client.Get("/v1/jobs/" + id);
    job = res ? nlohmann::json::parse(res->body, nullptr, false) : nlohmann::json();
    if (job.is_object() && (job["state"] == "failed" || job["state"] == "succeeded")) return job;
  }
  return job;
}

TEST(HttpAbuse, TheOperatorsLimitsAreCeilingsOfTheSpecs) {
  // The Cornell bake is resident above 30 MiB for seconds and takes about 25 s.
  Server memory("abuse_memory_ceiling", {"--job-memory-limit", "24MiB"});
  const auto capped = bakeToTheEnd(memory, R"({"limits": {"memory_mib": 1e9, "wall_s": 1e9}})");
  EXPECT_EQ(capped["state"], "failed") << capped.dump();
  EXPECT_NE(capped.value("message", "").find("memory limit of 24.0 MiB"), std::string::npos) << capped.dump();

  Server time("abuse_time_ceiling", {"--job-time-limit", "2"});
  const auto start = Clock::now();
  const auto late = bakeToTheEnd(time, R"({"limits": {"wall_s": 1e9}})");
  EXPECT_EQ(late["state"], "failed") << late.dump();
  EXPECT_NE(late.value("message", "").find("time limit of 2 s"), std::string::npos) << late.dump();
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 10.0);
}

// POST /v1/jobs with a scene (and a spec); the answer's status and error.
std::pair<int, std::string> upload(const Server& server, const std::string& scene_name, const std::string& scene,
                                   const std::string& spec = "") {
  httplib::Client client("127.0.0.1", server.port());
  httplib::MultipartFormDataItems items{{"scene", scene, scene_name, "model/gltf+json"}};
  if (!spec.empty()) items.push_back({"spec", spec, "spec.json", "application/json"});
  const auto res = client.Post("/v1/jobs", items);
  if (!res) return {0, "no answer"};
  const auto body = nlohmann::json::parse(res->body, nullptr, false);
  return {res->status, body.is_object() ? body.value("error", res->body) : res->body};
}

TEST(HttpAbuse, HostileScenesAndSpecsGet400) {
  Server server("abuse_scenes", {"--max-scene-json", "1MiB"});
  const std::string cornell = test::readText(test::sourceDir() / "examples" / "cornell_box.gltf");
  const auto expect400 = [&](const std::pair<int, std::string>& answer, const std::string& mentions) {
    EXPECT_EQ(answer.first, 400) << answer.second;
    EXPECT_NE(answer.second.find(mentions), std::string::npos) << answer.second;
  };
  // An accessor of 1e8 elements and no buffer view: 6 kB that a bake would make 566 MiB of.
  nlohmann::json bomb = nlohmann::json::parse(cornell);
  bomb["accessors"].push_back({{"componentType", 5126}, {"count", 100000000}, {"type", "VEC3"}});
  expect400(upload(server, "bomb.gltf", bomb.dump()), "--max-accessor-elements");
  bomb["accessors"].back()["count"] = 10000000;
  expect400(upload(server, "bomb.gltf", bomb.dump()), "elements without a buffer view");

  // 100,000 levels of nesting in extras (the bake's glTF library died of it).
  const std::string deep =
      cornell.substr(0, cornell.rfind('}')) + ",\"extras\":" + std::string(100000, '[') + std::string(100000, ']') + "}";
  expect400(upload(server, "deep.gltf", deep), "nested deeper than 64 levels");
  expect400(upload(server, "cornell_box.gltf", cornell, "{\"extras\": " + std::string(1000, '[') + "}"),
            "part 'spec': nested deeper");

  // Invalid UTF-8 in the spec, in the scene and in a file name: 400 naming the part, not 500.
  expect400(upload(server, "cornell_box.gltf", cornell, "{\"residual\": \"\xff\"}"), "part 'spec': not valid UTF-8");
  expect400(upload(server, "utf8.gltf", cornell.substr(0, cornell.rfind('}')) + ",\"extras\":\"\xC3(\"}"),
            "part 'scene': utf8.gltf: not valid UTF-8");
  expect400(upload(server, "\xff.gltf", cornell), "is not a plain relative name");

  // 4 MiB of numbers: over the scene JSON cap, refused before it is parsed.
  const uint64_t before = residentBytes(server.pid());
  std::string numbers = R"({"asset": {"version": "2.0"}, "extras": [0)";
  while (numbers.size() < (4u << 20)) numbers += ",1";
  expect400(upload(server, "numbers.gltf", numbers + "]}"), "--max-scene-json");
  const uint64_t after = residentBytes(server.pid());
  std::cout << "server RSS around the 4 MiB scene: " << before / 1048576.0 << " -> " << after / 1048576.0 << " MiB\n";
  EXPECT_LT(after, before + 20 * 1048576);
  EXPECT_EQ(statusOf(roundTrip(server, kHealthz)), 200);
}

// The Cornell box with points from a CSV that is not one: the bake fails at once, quoting the file.
nlohmann::json failingJob(const Server& server) {
  httplib::Client client("127.0.0.1", server.port());
  const httplib::MultipartFormDataItems items{
      {"scene", test::readText(test::sourceDir() / "examples" / "cornell_box.gltf"), "cornell_box.gltf", "model/gltf+json"},
      {"file", "not,a,points\nfile\n", "grid.csv", "text/csv"},
      {"spec", R"({"points": "grid.csv"})", "spec.json", "application/json"}};
  const auto created = client.Post("/v1/jobs", items);
  if (!created || created->status != 201) return {{"error", created ? created->body : "no answer"}};
  const std::string id = nlohmann::json::parse(created->body)["id"];
  for (const auto end = Clock::now() + 30s; Clock::now() < end; std::this_thread::sleep_for(100ms)) {
    const auto res = client.Get("/v1/jobs/" + id);
    const auto job = res ? nlohmann::json::parse(res->body, nullptr, false) : nlohmann::json();
    if (job.is_object() && job.value("state", "") == "failed") return job;
  }
  return {{"id", id}, {"error", "did not fail in time"}};
}

TEST(HttpAbuse, PrivateStateAndPathsStayPrivateAndEndedJobsArePurged) {
  Server server("abuse_private", {});
  httplib::Client client("127.0.0.1", server.port());
  const auto job = failingJob(server);
  ASSERT_EQ(job.value("state", ""), "failed") << job.dump();
  const std::string id = job["id"];
  const std::string message = job.value("message", "");
  std::cout << "the failed job's message: " << message << "\n";
  EXPECT_NE(message.find("grid.csv"), std::string::npos) << message;
  EXPECT_EQ(message.find(server.data().string()), std::string::npos) << message;
  EXPECT_EQ(message.find("/jobs/"), std::string::npos) << message;

  // The bake's own state, however its name is spelled, is not served.
  const fs::path out = server.data() / "jobs" / id / "out";
  fs::create_directories(out);
  std::ofstream(out / "resume.json") << R"({"scene": "/srv/secret/path"})";
  std::ofstream(out / "checkpoint.sqlite") << "state";
  std::ofstream(out / "report.json") << "{}";
  // A NUL ends the name where the file system reads it: "resume.json%00.png" is resume.json.
  for (const char* name : {"resume.json", "./resume.json", ".//resume.json", "./checkpoint.sqlite", "a/../resume.json",
                           "%2e/resume.json", "resume.json%00", "resume.json%00.png", "checkpoint.sqlite%00x"}) {
    const auto res = client.Get("/v1/jobs/" + id + "/artifacts/" + name);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 404) << name << ": " << res->body;
  }
  EXPECT_EQ(client.Get("/v1/jobs/" + id + "/artifacts/./report.json")->status, 200);

  const auto metrics = client.Get("/metrics");
  ASSERT_TRUE(metrics);
  const auto disk = metrics->body.find("\nradiosity_disk_bytes ");
  ASSERT_NE(disk, std::string::npos) << metrics->body;
  EXPECT_GT(std::stoull(metrics->body.substr(disk + 22)), 0u);

  // Purged: the record and the folder are gone; a job that has not ended cannot be.
  const auto purged = client.Delete("/v1/jobs/" + id + "?purge=true");
  ASSERT_TRUE(purged);
  EXPECT_EQ(purged->status, 200) << purged->body;
  EXPECT_EQ(client.Get("/v1/jobs/" + id)->status, 404);
  EXPECT_FALSE(fs::exists(server.data() / "jobs" / id));
  const httplib::MultipartFormDataItems slow{
      {"scene", test::readText(test::sourceDir() / "examples" / "cornell_box.gltf"), "cornell_box.gltf", "model/gltf+json"},
      {"spec", R"({"oracle_tolerance": 1e-5, "residual": 0.001})", "spec.json", "application/json"}};
  const auto created = client.Post("/v1/jobs", slow);
  ASSERT_TRUE(created && created->status == 201);
  const std::string running = nlohmann::json::parse(created->body)["id"];
  const auto refused = client.Delete("/v1/jobs/" + running + "?purge=true");
  EXPECT_EQ(refused->status, 409) << refused->body;
  EXPECT_TRUE(fs::exists(server.data() / "jobs" / running));
  client.Delete("/v1/jobs/" + running);
}

TEST(HttpAbuse, TheRetentionTimeRemovesEndedJobs) {
  Server server("abuse_retention", {"--retention", "1"});
  const auto job = failingJob(server);
  ASSERT_EQ(job.value("state", ""), "failed") << job.dump();
  const std::string id = job["id"];
  httplib::Client client("127.0.0.1", server.port());
  bool gone = false;
  for (const auto end = Clock::now() + 5s; !gone && Clock::now() < end; std::this_thread::sleep_for(100ms))
    gone = client.Get("/v1/jobs/" + id)->status == 404;
  EXPECT_TRUE(gone) << "the job outlived its retention time by 4 s";
  EXPECT_FALSE(fs::exists(server.data() / "jobs" / id));
}

TEST(HttpAbuse, ASceneOfNumbersCostsTheServerLittle) {
  // Just under the default --max-scene-json (8 MiB), parsed whole: its last element is what is
  // wrong with it, so it is refused only after the parse (and no bake runs).
  Server server("abuse_numbers", {});
  std::string numbers = R"({"asset": {"version": "2.0"}, "extras": [0)";
  while (numbers.size() < (8u << 20) - 100) numbers += ",1";
  numbers += R"(], "buffers": [{"uri": "data:,", "byteLength": 100}]})";
  const uint64_t before = residentBytes(server.pid(), true);
  const auto [status, error] = upload(server, "numbers.gltf", numbers);
  const uint64_t after = residentBytes(server.pid(), true);
  std::cout << "server peak RSS around 8 MiB of numbers: " << before / 1048576.0 << " -> " << after / 1048576.0
            << " MiB\n";
  EXPECT_EQ(status, 400) << error;
  EXPECT_NE(error.find("buffers[0].byteLength"), std::string::npos) << error;
  EXPECT_LT(after, before + 40 * 1048576) << "parsing the scene took the server's memory";
}

// Tokens and their SHA-256 (printf %s TOKEN | sha256sum), as the clients file holds them.
constexpr const char* kAlice = "alice-token-0123456789";
constexpr const char* kBob = "bob-token-0123456789ab";
constexpr const char* kRoot = "root-token-0123456789a";
constexpr const char* kCarol = "carol-token-0123456789";
constexpr const char* kClients =
    "# name role sha256(token)\n"
    "alice submit 965b04f03a8200d4bff70f6df635c1d4d3e9c9a1d164d415efc95b9304bfbaf2\n"
    "bob submit 9325ca38e6e02cdf7833de47c7f56eb91c36bb6447dfb8987c05cd0b700e48a7\n"
    "root admin cfa8440d3847202b9373370307a3e18aa53e2f3ce975eb7d885d06ab9a9f0e8d\n";

TEST(HttpAbuse, ClientsSeeOnlyTheirJobsAndHaveQuotas) {
  const fs::path clients = test::freshTempDir("abuse_clients_file") / "clients";
  std::ofstream(clients) << kClients;
  Server server("abuse_clients", {"--clients-file", clients.string(), "--quota-jobs", "1"});
  const auto as = [&](const char* token) {
    httplib::Client c("127.0.0.1", server.port());
    c.set_bearer_token_auth(token);
    return c;
  };
  auto alice = as(kAlice), bob = as(kBob), root = as(kRoot);
  const httplib::MultipartFormDataItems slow{
      {"scene", test::readText(test::sourceDir() / "examples" / "cornell_box.gltf"), "cornell_box.gltf", "model/gltf+json"},
      {"spec", R"({"oracle_tolerance": 1e-5, "residual": 0.001})", "spec.json", "application/json"}};
  const httplib::Headers key{{"Idempotency-Key", "bake-1"}};
  const auto a = alice.Post("/v1/jobs", key, slow);
  const auto b = bob.Post("/v1/jobs", key, slow);
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->status, 201) << a->body;
  ASSERT_EQ(b->status, 201) << "the same key from another client must be another job: " << b->body;
  const std::string alices = nlohmann::json::parse(a->body)["id"], bobs = nlohmann::json::parse(b->body)["id"];
  EXPECT_NE(alices, bobs);

  // Bob cannot see, fetch or cancel Alice's job; his list holds his own.
  for (const std::string& path : {"/v1/jobs/" + alices, "/v1/jobs/" + alices + "/artifacts",
                                 "/v1/jobs/" + alices + "/artifacts/report.json"})
    EXPECT_EQ(bob.Get(path)->status, 404) << path;
  EXPECT_EQ(bob.Delete("/v1/jobs/" + alices)->status, 404);
  EXPECT_EQ(bob.Delete("/v1/jobs/" + alices + "?purge=true")->status, 404);
  const auto listed = nlohmann::json::parse(bob.Get("/v1/jobs")->body)["jobs"];
  ASSERT_EQ(listed.size(), 1u) << listed.dump();
  EXPECT_EQ(listed[0]["id"], bobs);
  EXPECT_EQ(nlohmann::json::parse(root.Get("/v1/jobs")->body)["jobs"].size(), 2u) << "an admin sees every job";

  // The quota: one job queued or running each.
  const auto over = alice.Post("/v1/jobs", slow);
  ASSERT_TRUE(over);
  EXPECT_EQ(over->status, 429) << over->body;
  EXPECT_EQ(over->get_header_value("Retry-After"), "30");
  EXPECT_NE(over->body.find("--quota-jobs"), std::string::npos) << over->body;
  const auto retried = alice.Post("/v1/jobs", key, slow);  // a retry is no new job: its answer is the job
  EXPECT_EQ(retried->status, 200) << retried->body;
  EXPECT_EQ(nlohmann::json::parse(retried->body)["id"], alices);

  EXPECT_EQ(alice.Get("/metrics")->status, 403);
  const auto metrics = root.Get("/metrics");
  EXPECT_NE(metrics->body.find("radiosity_client_jobs{client=\"alice\""), std::string::npos) << metrics->body;

  // SIGHUP re-reads the file: Bob is gone, Carol is in.
  std::ofstream(clients) << std::string(kClients).substr(0, std::string(kClients).find("bob ")) +
                                "root admin cfa8440d3847202b9373370307a3e18aa53e2f3ce975eb7d885d06ab9a9f0e8d\n"
                                "carol submit 864a0c29174325896ebec2efe8e2821285da767edbd01847d8ad7efae9bd2439\n";
  ::kill(server.pid(), SIGHUP);
  auto carol = as(kCarol);
  bool reloaded = false;
  for (const auto end = Clock::now() + 5s; !reloaded && Clock::now() < end; std::this_thread::sleep_for(50ms))
    reloaded = carol.Get("/v1/jobs")->status == 200;
  EXPECT_TRUE(reloaded);
  EXPECT_EQ(bob.Get("/v1/jobs")->status, 401);
  EXPECT_EQ(alice.Delete("/v1/jobs/" + alices)->status, 200);
  EXPECT_EQ(root.Delete("/v1/jobs/" + bobs)->status, 200);
}

// GET /v1/jobs/{id}/report: the owner's page (text/html, pictures inside, a policy that runs
// nothing), nobody else's; report.html as an artifact is a download, never a page.
TEST(HttpAbuse, TheReportIsItsOwnersAndRunsNothing) {
  const fs::path clients = test::freshTempDir("abuse_report_clients") / "clients";
  std::ofstream(clients) << kClients;
  Server server("abuse_report", {"--clients-file", clients.string()});
  const auto as = [&](const char* token) {
    httplib::Client c("127.0.0.1", server.port());
    c.set_bearer_token_auth(token);
    return c;
  };
  auto alice = as(kAlice), bob = as(kBob);
  const httplib::MultipartFormDataItems items{
      {"scene", test::readText(test::sourceDir() / "examples" / "cornell_box.gltf"), "cornell_box.gltf", "model/gltf+json"},
      {"spec", R"({"residual": 0.05})", "spec.json", "application/json"}};
  const auto created = alice.Post("/v1/jobs", items);
  ASSERT_TRUE(created && created->status == 201) << (created ? created->body : "no answer");
  const std::string id = nlohmann::json::parse(created->body)["id"];
  std::string state;
  // A Cornell bake takes seconds alone; 300 s leaves room for a loaded CI machine.
  for (const auto end = Clock::now() + 300s; Clock::now() < end && state != "succeeded" && state != "failed";
       std::this_thread::sleep_for(100ms))
    state = nlohmann::json::parse(alice.Get("/v1/jobs/" + id)->body).value("state", "");
  ASSERT_EQ(state, "succeeded");

  const auto page = alice.Get("/v1/jobs/" + id + "/report");
  ASSERT_TRUE(page);
  ASSERT_EQ(page->status, 200) << page->body;
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  const std::string policy = page->get_header_value("Content-Security-Policy");
  EXPECT_NE(policy.find("default-src 'none'"), std::string::npos) << policy;
  EXPECT_NE(policy.find("sandbox"), std::string::npos) << policy;
  EXPECT_EQ(policy.find("script"), std::string::npos) << "no script source may be allowed: " << policy;
  EXPECT_EQ(page->get_header_value("X-Content-Type-Options"), "nosniff");
  EXPECT_NE(page->body.find("<h1>Lighting report: cornell_box.gltf</h1>"), std::string::npos);
  // The pictures travel inside: a script-free page cannot send the token their URLs need.
  EXPECT_NE(page->body.find("src=\"data:image/png;base64,"), std::string::npos);
  EXPECT_NE(page->body.find("src=\"data:image/svg+xml;base64,"), std::string::npos);
  EXPECT_EQ(page->body.find("src=\"preview.png\""), std::string::npos);
  EXPECT_EQ(page->body.find("<script"), std::string::npos);

  EXPECT_EQ(bob.Get("/v1/jobs/" + id + "/report")->status, 404) << "another client's report is not there for him";
  httplib::Client anonymous("127.0.0.1", server.port());
  EXPECT_EQ(anonymous.Get("/v1/jobs/" + id + "/report")->status, 401);
  EXPECT_EQ(alice.Get("/v1/jobs/0123456789abcdef0123456789abcdef/report")->status, 404);

  const auto artifact = alice.Get("/v1/jobs/" + id + "/artifacts/report.html");
  ASSERT_TRUE(artifact);
  EXPECT_EQ(artifact->status, 200);
  EXPECT_EQ(artifact->get_header_value("Content-Type"), "application/octet-stream");
  EXPECT_EQ(artifact->get_header_value("X-Content-Type-Options"), "nosniff");
  EXPECT_NE(artifact->get_header_value("Content-Security-Policy").find("sandbox"), std::string::npos);
  const auto svg = alice.Get("/v1/jobs/" + id + "/artifacts/convergence.svg");
  EXPECT_EQ(svg->get_header_value("Content-Type"), "image/svg+xml");
  EXPECT_NE(svg->get_header_value("Content-Security-Policy").find("sandbox"), std::string::npos);
  EXPECT_EQ(alice.Get("/v1/jobs/" + id + "/artifacts/preview_falsecolour.png")->status, 200);
}

}  // namespace
}  // namespace rad
