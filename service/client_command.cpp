// The client of the job service: submit, status, fetch, cancel, list.
#include "engine/core/types.h"
#include "jobs/job_spec.h"
#include "jobs/upload_check.h"
#include "service/commands.h"

#include <httplib.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

namespace rad::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::string_view kClientUsage =
    "usage: radiosity submit SCENE.(gltf|glb) [--file F]... [--spec JOB.json] [--wait] [options]\n"
    "       radiosity status ID [--json] [options]\n"
    "       radiosity fetch ID --out DIR [options]\n"
    "       radiosity cancel ID [options]\n"
    "       radiosity list [--json] [options]\n"
    "\n"
    "Talks to a 'radiosity serve' endpoint. submit uploads the scene with the files it refers to\n"
    "(buffers, images, IES files; found next to it), each --file, and the job spec (and its points\n"
    "file), and prints the job id; --wait then shows progress and exits 0 only if the bake succeeds.\n"
    "fetch writes the job's artifacts into DIR in the layout of a local bake.\n"
    "\n"
    "options:\n"
    "  --server URL           the endpoint, e.g. http://127.0.0.1:8080 ($RADIOSITY_SERVER)\n"
    "  --token-file F         file holding the bearer token ($RADIOSITY_TOKEN_FILE)\n"
    "  --file F               (submit) another file for the job: .bin, image, .ies, .ldt, .csv\n"
    "  --spec JOB.json        (submit) the job spec\n"
    "  --idempotency-key K    (submit) the same key returns the same job\n"
    "  --wait                 (submit) wait for the job to end, showing progress\n"
    "  --json                 (status, list) print JSON\n"
    "  --out DIR              (fetch) where to write the artifacts\n"
    "  -h, --help             this help\n";

constexpr std::array<std::string_view, 6> kClientFlags{"--server", "--token-file", "--file",
                                                       "--spec",   "--idempotency-key", "--out"};
constexpr std::array<std::string_view, 2> kClientSwitches{"--wait", "--json"};

struct Connection {
  std::unique_ptr<httplib::Client> client;
  httplib::Headers headers;
  std::string server;
};

std::string fromEnvironment(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "";
}

Connection connect(const ParsedArgs& args) {
  std::string server = args.value("--server").value_or(fromEnvironment("RADIOSITY_SERVER"));
  if (server.empty()) throw UsageError("missing --server URL (or set RADIOSITY_SERVER)");
  if (!server.starts_with("http://") && !server.starts_with("https://"))
    throw UsageError("--server: expected http://HOST:PORT, got '" + server + "'");
  while (server.ends_with('/')) server.pop_back();
  Connection c{std::make_unique<httplib::Client>(server), {}, server};
  c.client->set_connection_timeout(10, 0);
  c.client->set_read_timeout(300, 0);
  const std::string token_file = args.value("--token-file").value_or(fromEnvironment("RADIOSITY_TOKEN_FILE"));
  if (!token_file.empty()) c.headers.emplace("Authorization", "Bearer " + readTokenFile(token_file));
  return c;
}

// The JSON answer of a request; throws a one-line error naming the server and what it said.
json answer(const Connection& c, const httplib::Result& result, const std::string& what) {
  if (!result) throw std::runtime_error(c.server + ": " + what + ": " + httplib::to_string(result.error()));
  json body = json::parse(result->body, nullptr, false);
  if (result->status >= 400) {
    const std::string message = body.is_object() && body.contains("error") ? body["error"].get<std::string>() : result->body;
    throw std::runtime_error(c.server + ": " + what + ": HTTP " + std::to_string(result->status) + ": " + message);
  }
  if (body.is_discarded()) throw std::runtime_error(c.server + ": " + what + ": the answer is not JSON");
  return body;
}

std::string fileText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void addFile(httplib::MultipartFormDataItems& items, const std::string& part, const fs::path& file,
             const std::string& name) {
  if (!jobs::safeUploadName(name))
    throw InputError(file.string() + ": '" + name + "' cannot be uploaded (plain relative names only)");
  for (const auto& item : items)
    if (item.filename == name) return;
  items.push_back({part, fileText(file), name, "application/octet-stream"});
}

httplib::MultipartFormDataItems submission(const ParsedArgs& args) {
  const fs::path scene = args.positional.at(0);
  httplib::MultipartFormDataItems items;
  addFile(items, "scene", scene, scene.filename().string());
  for (const auto& reference : jobs::externalReferences(scene))
    if (fs::exists(scene.parent_path() / reference)) addFile(items, "file", scene.parent_path() / reference, reference);
  for (const auto& extra : args.valuesOf("--file")) addFile(items, "file", extra, fs::path(extra).filename().string());
  if (const auto spec_file = args.value("--spec")) {
    const std::string text = fileText(*spec_file);
    items.push_back({"spec", text, "spec.json", "application/json"});
    // The files the spec names go with it, under the names the spec uses.
    const json spec = json::parse(text, nullptr, false);
    const fs::path spec_folder = fs::path(*spec_file).parent_path();
    const auto send = [&](const json& value) {
      if (!value.is_string()) return;
      std::string name = value.get<std::string>();
      name = name.substr(0, name.rfind('#'));  // spectra: FILE.csv#COLUMN
      if (!name.empty() && fs::exists(spec_folder / name)) addFile(items, "file", spec_folder / name, name);
    };
    if (spec.is_object()) {
      if (spec.contains("points")) send(spec["points"]);
      for (const char* key : {"lights", "spectra"})
        if (spec.contains(key) && spec[key].is_object())
          for (const auto& [target, file] : spec[key].items()) send(file);
    }
  }
  return items;
}

std::string progressLine(const json& job) {
  const json& p = job.value("progress", json::object());
  std::ostringstream line;
  line << job.value("state", "?");
  if (p.contains("phase")) line << "  " << p["phase"].get<std::string>();
  if (p.contains("unshot_fraction") && p.contains("target_residual")) {
    const double unshot = p["unshot_fraction"].get<double>();
    const double target = p["target_residual"].get<double>();
    // Progress in log space: from 1 (nothing shot) to the target.
    const double done = unshot >= 1.0 ? 0.0 : std::clamp(std::log(unshot) / std::log(target), 0.0, 1.0);
    const int bar = static_cast<int>(done * 20.0 + 0.5);
    line << "  [" << std::string(bar, '#') << std::string(20 - bar, '.') << "]  residual " << unshot << " -> " << target;
  }
  if (p.contains("elapsed_s")) line << "  elapsed " << static_cast<long>(p["elapsed_s"].get<double>()) << " s";
  if (p.contains("solve_eta_s") && p["solve_eta_s"].is_number())
    line << "  ETA " << static_cast<long>(p["solve_eta_s"].get<double>() + 0.5) << " s";
  return line.str();
}

int waitFor(const Connection& c, const std::string& id) {
  const bool terminal = isatty(STDERR_FILENO) != 0;
  std::string last;
  while (true) {
    const json job = answer(c, c.client->Get("/v1/jobs/" + id, c.headers), "status of " + id);
    const std::string state = job.value("state", "");
    const std::string line = progressLine(job);
    if (terminal) std::fprintf(stderr, "\r\033[K%s", line.c_str());
    else if (line != last && job.value("progress", json::object()).value("phase", "") != "solve") std::fprintf(stderr, "%s\n", line.c_str());
    last = line;
    if (state == "succeeded" || state == "failed" || state == "cancelled") {
      if (terminal) std::fprintf(stderr, "\n");
      if (state != "succeeded") {
        std::cerr << "radiosity: job " << id << " " << state << ": " << job.value("message", "") << "\n";
        return kFailure;
      }
      return kOk;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
}

int submit(const ParsedArgs& args) {
  if (args.positional.size() != 1) throw UsageError("expected one SCENE (a .gltf or .glb file)");
  const Connection c = connect(args);
  httplib::Headers headers = c.headers;
  if (const auto key = args.value("--idempotency-key")) headers.emplace("Idempotency-Key", *key);
  const json created = answer(c, c.client->Post("/v1/jobs", headers, submission(args)), "submit");
  const std::string id = created.at("id");
  std::cout << id << std::endl;
  return args.has("--wait") ? waitFor(c, id) : kOk;
}

std::string requireId(const ParsedArgs& args) {
  if (args.positional.size() != 1) throw UsageError("expected one job ID");
  return args.positional[0];
}

int status(const ParsedArgs& args) {
  const Connection c = connect(args);
  const std::string id = requireId(args);
  const json job = answer(c, c.client->Get("/v1/jobs/" + id, c.headers), "status of " + id);
  if (args.has("--json")) std::cout << job.dump(2) << "\n";
  else std::cout << id << "  " << progressLine(job) << (job.value("message", "").empty() ? "" : "  " + job.value("message", "")) << "\n";
  return kOk;
}

int cancel(const ParsedArgs& args) {
  const Connection c = connect(args);
  const std::string id = requireId(args);
  const json job = answer(c, c.client->Delete("/v1/jobs/" + id, c.headers), "cancel " + id);
  std::cout << id << "  " << job.value("state", "") << (job.value("cancel_requested", false) ? " (cancelling)" : "") << "\n";
  return kOk;
}

int list(const ParsedArgs& args) {
  const Connection c = connect(args);
  json all = json::array();
  std::string after;
  do {
    const std::string path = "/v1/jobs?limit=500" + (after.empty() ? "" : "&after=" + after);
    const json page = answer(c, c.client->Get(path, c.headers), "list");
    for (const auto& job : page.at("jobs")) all.push_back(job);
    after = page.at("next").is_string() ? page["next"].get<std::string>() : "";
  } while (!after.empty());
  if (args.has("--json")) {
    std::cout << all.dump(2) << "\n";
  } else {
    for (const auto& job : all)
      std::cout << job.value("id", "") << "  " << job.value("state", "") << "  " << job.value("scene", "") << "\n";
  }
  return kOk;
}

int fetch(const ParsedArgs& args) {
  const Connection c = connect(args);
  const std::string id = requireId(args);
  const auto out = args.value("--out");
  if (!out || out->empty()) throw UsageError("missing --out DIR");
  const json listing = answer(c, c.client->Get("/v1/jobs/" + id + "/artifacts", c.headers), "artifacts of " + id);
  if (listing.value("state", "") != "succeeded")
    throw std::runtime_error("job " + id + " is " + listing.value("state", "?") + ", not succeeded: nothing to fetch");
  fs::create_directories(*out);
  for (const auto& artifact : listing.at("artifacts")) {
    const std::string name = artifact.at("name");
    // The server is trusted no more than an upload: its names must stay inside DIR.
    const auto target = jobs::resolveInside(*out, name);
    if (!target) throw std::runtime_error(c.server + ": artifact name '" + name + "' leads outside " + *out);
    fs::create_directories(target->parent_path());
    std::ofstream file(*target, std::ios::binary | std::ios::trunc);
    const auto result = c.client->Get("/v1/jobs/" + id + "/artifacts/" + name, c.headers,
                                      [&](const char* data, size_t length) {
                                        file.write(data, static_cast<std::streamsize>(length));
                                        return static_cast<bool>(file);
                                      });
    if (!result || result->status != 200 || !file)
      throw std::runtime_error(c.server + ": fetching '" + name + "' failed" +
                               (result ? ": HTTP " + std::to_string(result->status) : ": " + httplib::to_string(result.error())));
  }
  std::cout << "fetched " << listing.at("artifacts").size() << " files into " << *out << "\n";
  return kOk;
}

}  // namespace

std::string readTokenFile(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot read the token file");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string token = text.str();
  const auto first = token.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) throw InputError(file.string() + ": the token file is empty");
  return token.substr(first, token.find_last_not_of(" \t\r\n") - first + 1);
}


int runClient(std::string_view command, std::span<const std::string> rest) {
  const ParsedArgs args = parseArgs(rest, kClientFlags, kClientSwitches);
  if (args.help) {
    std::cout << kClientUsage;
    return kOk;
  }
  if (command == "submit") return submit(args);
  if (command == "status") return status(args);
  if (command == "fetch") return fetch(args);
  if (command == "cancel") return cancel(args);
  return list(args);
}

}  // namespace rad::cli
