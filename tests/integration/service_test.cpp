// The job service end to end: the real `radiosity serve` on loopback, driven over HTTP and by the
// `radiosity` client, with real scenes from tests/data and the bundled example.
#include "tests/scenes/classroom_circuits.h"
#include "tests/server_process.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

namespace rad {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

constexpr const char* kToken = "test-token-0123456789abcdef";

using test::readText;

// `radiosity serve` as a child process on a free loopback port.
class Server {
 public:
  Server(fs::path data, int workers) : data_(std::move(data)), workers_(workers) {
    std::ofstream(data_.parent_path() / "token") << kToken << "\n";
    start();
  }
  ~Server() { kill(SIGKILL); }

  void start() {
    try {
      const test::ServerProcess started = test::startServer(
          test::cliPath().string(),
          {"--data", data_.string(), "--token-file", tokenFile().string(), "--workers", std::to_string(workers_)},
          data_.parent_path() / "server.log");
      pid_ = started.pid;
      url_ = started.url;
    } catch (const std::runtime_error& e) {
      FAIL() << e.what();
    }
  }

  void kill(int signal) {
    if (pid_ <= 0) return;
    ::kill(pid_, signal);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  const std::string& url() const { return url_; }
  httplib::Client client(bool authorised = true) const {
    httplib::Client c(url_);
    c.set_read_timeout(60, 0);
    if (authorised) c.set_bearer_token_auth(kToken);
    return c;
  }
  fs::path tokenFile() const { return data_.parent_path() / "token"; }

 private:
  fs::path data_;
  int workers_;
  pid_t pid_ = -1;
  std::string url_;
};

json jobStatus(const Server& server, const std::string& id) {
  auto c = server.client();
  const auto res = c.Get("/v1/jobs/" + id);
  if (!res || res->status != 200) return json::object();
  return json::parse(res->body);
}

// Polls until the job is in a final state (or `state_wanted` is reached); returns its last status.
json waitForJob(const Server& server, const std::string& id, const std::string& state_wanted = "",
                std::chrono::seconds timeout = 300s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  json job;
  while (std::chrono::steady_clock::now() < deadline) {
    job = jobStatus(server, id);
    const std::string state = job.value("state", "");
    if (state == state_wanted || state == "succeeded" || state == "failed" || state == "cancelled") return job;
    std::this_thread::sleep_for(50ms);
  }
  ADD_FAILURE() << "job " << id << " did not end in time: " << job.dump();
  return job;
}

httplib::MultipartFormDataItems sceneUpload(const fs::path& scene, const std::string& spec = "") {
  httplib::MultipartFormDataItems items{{"scene", readText(scene), scene.filename().string(), "model/gltf+json"}};
  if (!spec.empty()) items.push_back({"spec", spec, "spec.json", "application/json"});
  return items;
}

std::string submit(const Server& server, const httplib::MultipartFormDataItems& items) {
  auto c = server.client();
  const auto res = c.Post("/v1/jobs", items);
  if (!res) {
    ADD_FAILURE() << "no answer";
    return "";
  }
  EXPECT_EQ(res->status, 201) << res->body;
  return json::parse(res->body).value("id", "");
}

fs::path cornell() { return test::sourceDir() / "examples" / "cornell_box.gltf"; }

// Runs the radiosity client; returns its exit code.
int runClient(const std::vector<std::string>& args, const fs::path& log) {
  std::string command = test::cliPath().string();
  for (const auto& a : args) command += " '" + a + "'";
  command += " > '" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void expectHealthy(const Server& server) {
  auto c = server.client(false);
  const auto res = c.Get("/healthz");
  ASSERT_TRUE(res) << "the server no longer answers";
  EXPECT_EQ(res->status, 200);
}

void expectJsonError(const httplib::Result& res, int status, const std::string& mentions) {
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, status) << res->body;
  const json body = json::parse(res->body, nullptr, false);
  ASSERT_TRUE(body.is_object() && body.contains("error")) << res->body;
  EXPECT_NE(body["error"].get<std::string>().find(mentions), std::string::npos) << res->body;
}

int portOf(const Server& server) { return std::stoi(server.url().substr(server.url().rfind(':') + 1)); }

std::string requestHead(const std::string& content_length) {
  return "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + std::string(kToken) +
         "\r\nContent-Type: multipart/form-data; boundary=XyZ\r\nContent-Length: " + content_length + "\r\n\r\n";
}

// Sends raw bytes on a fresh connection; with `read_answer`, returns what comes back within 10 s.
std::string rawExchange(const Server& server, const std::string& bytes, bool read_answer) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(portOf(server)));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string answer;
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0 &&
      send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL) > 0 && read_answer) {
    timeval timeout{10, 0};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    char buffer[4096];
    for (ssize_t n; (n = recv(fd, buffer, sizeof buffer, 0)) > 0;) answer.append(buffer, static_cast<size_t>(n));
  }
  close(fd);
  return answer;
}

TEST(Service, RefusesRequestsWithoutTheToken) {
  const fs::path dir = test::freshTempDir("service_auth");
  Server server(dir / "data", 1);
  auto anonymous = server.client(false);
  expectJsonError(anonymous.Get("/v1/jobs"), 401, "bearer token");
  expectJsonError(anonymous.Post("/v1/jobs", sceneUpload(cornell())), 401, "bearer token");
  httplib::Client wrong(server.url());
  wrong.set_bearer_token_auth("not-the-token-at-all");
  expectJsonError(wrong.Get("/metrics"), 401, "bearer token");
  expectHealthy(server);
  EXPECT_EQ(server.client().Get("/v1/jobs")->status, 200);
  EXPECT_TRUE(fs::is_empty(dir / "data" / "jobs")) << "a refused upload left files";
}

TEST(Service, SubmitWaitFetchGivesTheLocalBake) {
  const fs::path dir = test::freshTempDir("service_roundtrip");
  Server server(dir / "data", 1);
  const fs::path log = dir / "client.log";
  ASSERT_EQ(runClient({"submit", cornell().string(), "--server", server.url(), "--token-file",
                       server.tokenFile().string(), "--wait"}, log), 0) << readText(log);
  const std::string id = readText(log).substr(0, 32);
  ASSERT_EQ(runClient({"fetch", id, "--out", (dir / "fetched").string(), "--server", server.url(),
                       "--token-file", server.tokenFile().string()}, dir / "fetch.log"), 0)
      << readText(dir / "fetch.log");
  ASSERT_EQ(runClient({"bake", cornell().string(), "--out", (dir / "local").string()}, dir / "bake.log"), 0)
      << readText(dir / "bake.log");

  for (const auto* name : {"scene.glb", "lightmaps/page_000.exr", "report.json", "preview.png", "convergence.svg"}) {
    EXPECT_TRUE(fs::exists(dir / "fetched" / name)) << name;
  }
  // The same bake: the same lightmap texels, element count and residual.
  EXPECT_EQ(readText(dir / "fetched" / "lightmaps/page_000.exr"), readText(dir / "local" / "lightmaps/page_000.exr"));
  const json remote = json::parse(readText(dir / "fetched" / "report.json"));
  const json local = json::parse(readText(dir / "local" / "report.json"));
  EXPECT_EQ(remote["result"]["elements"], local["result"]["elements"]);
  EXPECT_EQ(remote["result"]["unshot_fraction"], local["result"]["unshot_fraction"]);

  const json job = jobStatus(server, id);
  EXPECT_EQ(job["state"], "succeeded");
  EXPECT_EQ(job["progress"]["phase"], "done");
  EXPECT_GT(job["progress"]["series"].size(), 0u);
  EXPECT_GT(job["progress"]["peak_rss_bytes"].get<double>(), 0.0);
  const auto metrics = server.client().Get("/metrics");
  EXPECT_NE(metrics->body.find("radiosity_jobs{state=\"succeeded\"} 1"), std::string::npos) << metrics->body;
  EXPECT_NE(metrics->body.find("radiosity_bake_duration_seconds_count 1"), std::string::npos);
  EXPECT_NE(metrics->body.find("radiosity_executor_queue_depth{executor=\"local\"} 0"), std::string::npos);

  // Structured logs: every line is a JSON object; the job's events carry its id.
  std::istringstream server_log(readText(dir / "server.log"));
  std::set<std::string> events_of_job;
  for (std::string line; std::getline(server_log, line);) {
    const json entry = json::parse(line, nullptr, false);
    ASSERT_TRUE(entry.is_object() && entry.contains("time") && entry.contains("event")) << line;
    if (entry.value("job", "") == id) events_of_job.insert(entry["event"].get<std::string>());
  }
  for (const auto* event : {"job_submitted", "job_started", "job_finished", "http_request"})
    EXPECT_TRUE(events_of_job.count(event)) << "no " << event << " line with the job id";
}

TEST(Service, SubmitSendsTheFilesTheSpecNames) {
  // The measured Cornell spectra, named by the spec next to it: submit must upload them, and the
  // bake must use them (its plan names the files). Six bands, not the default 81: what is checked
  // is that the files arrive, and 81 band solves took 200 s of this test on CI.
  const fs::path dir = test::freshTempDir("service_spec_files");
  Server server(dir / "data", 1);
  const fs::path spectra = test::testData() / "spectra";
  fs::copy_file(spectra / "cornell_box_reflectance.csv", dir / "reflectance.csv");
  fs::copy_file(spectra / "cornell_box_light.csv", dir / "light.csv");
  std::ofstream(dir / "spec.json") << R"({"spectra": {"material:red": "reflectance.csv#red",
      "material:green": "reflectance.csv#green", "light:light": "light.csv"},
      "spectral": {"type": "bands", "bands": 6}, "residual": 0.05})";
  const fs::path log = dir / "client.log";
  ASSERT_EQ(runClient({"submit", cornell().string(), "--spec", (dir / "spec.json").string(), "--server", server.url(),
                       "--token-file", server.tokenFile().string(), "--wait"}, log), 0) << readText(log);
  const std::string id = readText(log).substr(0, 32);
  const auto report = server.client().Get("/v1/jobs/" + id + "/artifacts/report.json");
  ASSERT_TRUE(report && report->status == 200);
  const std::string plan = json::parse(report->body)["plan"].dump();
  EXPECT_NE(plan.find("reflectance.csv"), std::string::npos) << plan;
  EXPECT_NE(plan.find("light.csv"), std::string::npos) << plan;
  // Nothing served names the server's folders: every artifact, fetched, read for its data path.
  ASSERT_EQ(runClient({"fetch", id, "--out", (dir / "fetched").string(), "--server", server.url(), "--token-file",
                       server.tokenFile().string()}, dir / "fetch.log"), 0)
      << readText(dir / "fetch.log");
  const std::string data_path = fs::absolute(dir / "data").string();
  size_t artifacts = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir / "fetched")) {
    if (!entry.is_regular_file()) continue;
    ++artifacts;
    EXPECT_EQ(readText(entry.path()).find(data_path), std::string::npos)
        << fs::relative(entry.path(), dir / "fetched") << " names " << data_path;
  }
  EXPECT_GT(artifacts, 5u);
}

// Light groups through the endpoint: the classroom's two rows as groups A and B; each group's
// store and lightmap pages are artifacts, and the rows' work-plane means add up to the all-on one.
TEST(Service, ALightGroupJobServesEachGroupsResults) {
  const fs::path dir = test::freshTempDir("service_light_groups");
  Server server(dir / "data", 1);
  const fs::path scene = scenes::writeClassroomCircuits(dir / "rows.glb", {1.0, 1.0});
  const json spec = {{"light_groups", {{"A", {scenes::classroomCircuit(0)}}, {"B", {scenes::classroomCircuit(1)}}}},
                     {"residual", 0.2}};
  std::ofstream(dir / "spec.json") << spec;
  const fs::path log = dir / "client.log";
  ASSERT_EQ(runClient({"submit", scene.string(), "--spec", (dir / "spec.json").string(), "--server", server.url(),
                       "--token-file", server.tokenFile().string(), "--wait"}, log), 0) << readText(log);
  const std::string id = readText(log).substr(0, 32);
  auto c = server.client();
  const auto report = c.Get("/v1/jobs/" + id + "/artifacts/report.json");
  ASSERT_TRUE(report && report->status == 200);
  const json r = json::parse(report->body);
  ASSERT_EQ(r["light_groups"].size(), 2u) << r.dump();
  double e_groups = 0.0;
  for (const json& g : r["light_groups"]) {
    for (const std::string& artifact : {g["store"].get<std::string>(), g["lightmaps"][0].get<std::string>()}) {
      const auto res = c.Get("/v1/jobs/" + id + "/artifacts/" + artifact);
      ASSERT_TRUE(res);
      EXPECT_EQ(res->status, 200) << artifact;
      EXPECT_GT(res->body.size(), 1000u) << artifact;
    }
    e_groups += g["lighting"]["grids"][0]["stats"]["E_mean"].get<double>();
  }
  EXPECT_NEAR(e_groups / r["lighting"]["grids"][0]["stats"]["E_mean"].get<double>(), 1.0, 0.01);
}

TEST(Service, HostileUploadsGetAClearErrorAndTheServerKeepsServing) {
  const fs::path dir = test::freshTempDir("service_hostile");
  Server server(dir / "data", 1);
  auto c = server.client();

  httplib::MultipartFormDataItems garbage{{"scene", std::string("\x00\x01garbage\xff", 11), "scene.glb", ""}};
  expectJsonError(c.Post("/v1/jobs", garbage), 400, "scene.glb");

  const std::string climbing = R"({"asset":{"version":"2.0"},"buffers":[{"uri":"../../../etc/passwd","byteLength":16}]})";
  expectJsonError(c.Post("/v1/jobs", httplib::MultipartFormDataItems{{"scene", climbing, "scene.gltf", ""}}), 400,
                  "outside the upload");

  const std::string huge = R"({"asset":{"version":"2.0"},"buffers":[{"uri":"data.bin","byteLength":4000000000000}]})";
  expectJsonError(c.Post("/v1/jobs", httplib::MultipartFormDataItems{{"scene", huge, "scene.gltf", ""},
                                                                   {"file", "tiny", "data.bin", ""}}),
                  400, "4000000000000");

  expectJsonError(c.Post("/v1/jobs", "{\"scene\": 1}", "application/json"), 415, "multipart/form-data");
  expectJsonError(c.Post("/v1/jobs", httplib::MultipartFormDataItems{{"scene", "x", "../evil.gltf", ""}}), 400,
                  "not a plain relative name");
  expectJsonError(c.Post("/v1/jobs", sceneUpload(cornell(), R"({"points": "/etc/passwd"})")), 400,
                  "outside the job's folder");
  expectJsonError(c.Post("/v1/jobs", sceneUpload(cornell(), R"({"basis": "fancy"})")), 400, "available:");

  // A multipart body whose closing boundary never comes.
  const std::string truncated = "--XyZ\r\nContent-Disposition: form-data; name=\"scene\"; filename=\"a.gltf\"\r\n\r\n{\"asset\":";
  const auto cut = c.Post("/v1/jobs", truncated, "multipart/form-data; boundary=XyZ");
  ASSERT_TRUE(cut);
  EXPECT_EQ(cut->status, 400) << cut->body;
  EXPECT_TRUE(json::parse(cut->body, nullptr, false).contains("error")) << cut->body;

  // A connection dropped in the middle of its body.
  rawExchange(server, requestHead("100000") + truncated, false);
  // A body declared larger than --max-upload (1 GiB by default) is refused before it is read.
  const std::string refused = rawExchange(server, requestHead("2000000000000"), true);
  EXPECT_TRUE(refused.starts_with("HTTP/1.1 413")) << refused;

  // A scene that passes the upload checks but fails in the bake: a failed job with its reason.
  const std::string no_geometry = R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[]}],"scene":0})";
  const std::string id = submit(server, {{"scene", no_geometry, "empty.gltf", ""}});
  const json job = waitForJob(server, id);
  EXPECT_EQ(job["state"], "failed");
  EXPECT_NE(job.value("message", "").find("no geometry"), std::string::npos) << job.dump();

  expectHealthy(server);
  const auto list = json::parse(c.Get("/v1/jobs")->body);
  EXPECT_EQ(list["jobs"].size(), 1u) << "only the bad bake became a job: " << list.dump();
  std::this_thread::sleep_for(200ms);
  EXPECT_TRUE(fs::is_empty(dir / "data" / "uploads")) << "refused uploads must leave nothing behind";
}

TEST(Service, AJobSurvivesTheServerBeingKilled) {
  const fs::path dir = test::freshTempDir("service_sigkill");
  Server server(dir / "data", 1);
  // What is checked is the service's recovery, not the light: a residual of 0.05 (with the unshot
  // light's estimate) keeps a loaded CI machine's bake within the wait.
  const std::string id = submit(server, sceneUpload(cornell(), R"({"residual": 0.05})"));
  const json running = waitForJob(server, id, "running");
  ASSERT_EQ(running["state"], "running") << running.dump();
  server.kill(SIGKILL);
  server.start();
  const json job = waitForJob(server, id);
  EXPECT_EQ(job["state"], "succeeded") << job.dump();
  EXPECT_EQ(job["attempts"], 2) << job.dump();
  const auto artifacts = json::parse(server.client().Get("/v1/jobs/" + id + "/artifacts")->body);
  EXPECT_GE(artifacts["artifacts"].size(), 6u) << artifacts.dump();
}

TEST(Service, FourJobsAtOnceAllSucceed) {
  const fs::path dir = test::freshTempDir("service_four");
  Server server(dir / "data", 2);
  std::vector<std::thread> clients;
  std::vector<std::string> ids(4);
  for (int i = 0; i < 4; ++i)
    clients.emplace_back([&, i] { ids[i] = submit(server, sceneUpload(cornell(), R"({"residual": 0.05})")); });
  for (auto& t : clients) t.join();
  for (const auto& id : ids) EXPECT_EQ(waitForJob(server, id)["state"], "succeeded") << id;
  // Pages of two cover the four jobs once each.
  auto c = server.client();
  const json first = json::parse(c.Get("/v1/jobs?limit=2")->body);
  ASSERT_TRUE(first["next"].is_string());
  const json second = json::parse(c.Get("/v1/jobs?limit=2&after=" + first["next"].get<std::string>())->body);
  EXPECT_EQ(first["jobs"].size() + second["jobs"].size(), 4u);
  EXPECT_TRUE(second["next"].is_null());
  expectJsonError(c.Get("/v1/jobs?limit=0"), 400, "limit");
}

TEST(Service, CancelLimitsAndIdempotency) {
  const fs::path dir = test::freshTempDir("service_cancel");
  Server server(dir / "data", 2);
  auto c = server.client();
  // A bake of about a minute, cancelled while it runs.
  const std::string slow = submit(server, sceneUpload(cornell(), R"({"oracle_tolerance": 1e-5, "residual": 0.001})"));
  ASSERT_EQ(waitForJob(server, slow, "running")["state"], "running");
  ASSERT_EQ(c.Delete("/v1/jobs/" + slow)->status, 200);
  const json cancelled = waitForJob(server, slow, "", 30s);
  EXPECT_EQ(cancelled["state"], "cancelled") << cancelled.dump();
  expectJsonError(c.Delete("/v1/jobs/" + slow), 409, "already ended");

  // The Cornell bake stays above 30 MiB for seconds (the process alone takes about 25): a 20 MiB
  // limit kills it, and says so.
  const std::string capped = submit(server, sceneUpload(cornell(), R"({"limits": {"memory_mib": 20}})"));
  const json failed = waitForJob(server, capped);
  EXPECT_EQ(failed["state"], "failed");
  EXPECT_NE(failed.value("message", "").find("memory limit of 20.0 MiB"), std::string::npos) << failed.dump();

  // The same Idempotency-Key gives back the same job.
  const httplib::Headers key{{"Idempotency-Key", "bake-42"}};
  const auto a = c.Post("/v1/jobs", key, sceneUpload(cornell()));
  const auto b = c.Post("/v1/jobs", key, sceneUpload(cornell()));
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->status, 201);
  EXPECT_EQ(b->status, 200);
  EXPECT_EQ(json::parse(a->body)["id"], json::parse(b->body)["id"]);
  expectJsonError(c.Get("/v1/jobs/" + json::parse(a->body)["id"].get<std::string>() + "/artifacts/../../jobs.sqlite"),
                  404, "no artifact");
  waitForJob(server, json::parse(a->body)["id"]);
}

}  // namespace
}  // namespace rad
