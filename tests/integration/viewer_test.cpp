// The viewer's HTTP side: `radiosity view DIR` serves the page, its scripts and DIR's files and
// nothing else; the job server answers the viewer's paths without the token and nothing more.
// (What the page shows is tests/browser's.)
#include "tests/server_process.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <httplib.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

namespace rad {
namespace {

namespace fs = std::filesystem;

void writeFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

// `radiosity <args>` as a child whose first stdout line names its URL; killed at the end.
class Child {
 public:
  explicit Child(std::vector<std::string> args) {
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe");
    args.insert(args.begin(), test::cliPath().string());
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      close(out[0]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out[1]);
    char c = 0;
    while (read(out[0], &c, 1) == 1 && c != '\n') first_line_ += c;
    close(out[0]);
    const auto at = first_line_.find("http://");
    if (at == std::string::npos) throw std::runtime_error("did not start: " + first_line_);
    url_ = first_line_.substr(at);
    if (url_.ends_with('/')) url_.pop_back();
  }
  ~Child() {
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  const std::string& url() const { return url_; }
  const std::string& firstLine() const { return first_line_; }

 private:
  pid_t pid_ = -1;
  std::string first_line_, url_;
};

struct Exit {
  int code;
  std::string err;
};

Exit runCli(const std::string& args) {
  const std::string command = "'" + test::cliPath().string() + "' " + args + " 2>&1 >/dev/null";
  FILE* pipe = popen(command.c_str(), "r");
  std::string err;
  char buffer[256];
  while (fgets(buffer, sizeof buffer, pipe)) err += buffer;
  const int status = pclose(pipe);
  return {WEXITSTATUS(status), err};
}

// A bake folder as `view` needs it (the page's content is not looked at here), a secret beside
// it and a symbolic link to the secret inside it.
fs::path bakeFolder() {
  const fs::path root = test::freshTempDir("viewer-http");
  writeFile(root / "bake" / "report.json", "{\"preview\": {}}\n");
  writeFile(root / "bake" / "scene.glb", "glTF");
  writeFile(root / "bake" / "lightmaps" / "page_000.exr", "exr");
  writeFile(root / "bake" / "resume.json", "{}");
  writeFile(root / "secret.txt", "the content of a file outside the bake");
  fs::create_symlink(root / "secret.txt", root / "bake" / "link.txt");
  return root / "bake";
}

TEST(View, ServesThePageItsScriptsAndTheBakeFolderOnly) {
  const fs::path bake = bakeFolder();
  const Child view({"view", bake.string(), "--port", "0"});
  EXPECT_EQ(view.firstLine(), "viewing " + bake.string() + " at " + view.url() + "/");
  httplib::Client client(view.url());

  const auto page = client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("viewer.js"), std::string::npos);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  // A browser runs a module only when its type is JavaScript's.
  for (const char* script : {"/viewer/viewer.js", "/viewer/three/three.module.js", "/viewer/three/three.core.js",
                             "/viewer/three/addons/loaders/GLTFLoader.js", "/viewer/three/addons/loaders/EXRLoader.js",
                             "/viewer/three/addons/controls/OrbitControls.js"}) {
    const auto res = client.Get(script);
    ASSERT_TRUE(res) << script;
    EXPECT_EQ(res->status, 200) << script;
    EXPECT_EQ(res->get_header_value("Content-Type"), "text/javascript; charset=utf-8") << script;
  }
  const auto exr = client.Get("/artifacts/lightmaps/page_000.exr");
  ASSERT_TRUE(exr);
  EXPECT_EQ(exr->status, 200);
  EXPECT_EQ(exr->body, "exr");

  for (const char* outside : {"/artifacts/../secret.txt", "/artifacts/%2e%2e/secret.txt", "/artifacts/link.txt",
                              "/artifacts//etc/passwd", "/artifacts/resume.json", "/viewer/../../bake/report.json",
                              "/artifacts/lightmaps/../../secret.txt"}) {
    const auto res = client.Get(outside);
    ASSERT_TRUE(res) << outside;
    EXPECT_EQ(res->status, 404) << outside;
    EXPECT_EQ(res->body.find("outside the bake"), std::string::npos) << outside;
  }
}

// /report: report.html with the pictures inside the folder as data: URIs, and nothing else; as an
// artifact the same file is a download, never a page.
TEST(View, ServesTheReportWithItsPicturesInsideAndNoScript) {
  const fs::path bake = bakeFolder();
  writeFile(bake / "grids" / "a.png", "PNG!");
  fs::create_symlink(bake.parent_path() / "secret.txt", bake / "out.png");  // a picture leading out
  writeFile(bake / "report.html",
            "<html><head></head><body><img class=\"plan\" src=\"grids/a.png\" alt=\"a\">"
            "<img src=\"../secret.txt\"><img src=\"out.png\"><img src=\"resume.json\"></body></html>\n");
  const Child view({"view", bake.string(), "--port", "0"});
  view.firstLine();
  httplib::Client client(view.url());
  const auto page = client.Get("/report");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_EQ(page->get_header_value("Content-Security-Policy"),
            "default-src 'none'; img-src data:; style-src 'unsafe-inline'; base-uri 'none'; form-action 'none'; "
            "frame-ancestors 'none'; sandbox");
  EXPECT_EQ(page->get_header_value("X-Content-Type-Options"), "nosniff");
  EXPECT_NE(page->body.find("<img class=\"plan\" src=\"data:image/png;base64,UE5HIQ==\" alt=\"a\">"), std::string::npos)
      << page->body;
  // What is outside the folder, a link out of it, or no picture keeps its src and is not read.
  for (const char* kept : {"src=\"../secret.txt\"", "src=\"out.png\"", "src=\"resume.json\""})
    EXPECT_NE(page->body.find(kept), std::string::npos) << kept;
  const auto artifact = client.Get("/artifacts/report.html");
  ASSERT_TRUE(artifact);
  EXPECT_EQ(artifact->get_header_value("Content-Type"), "application/octet-stream");
  EXPECT_EQ(artifact->get_header_value("X-Content-Type-Options"), "nosniff");
}

TEST(View, RefusesAnotherThanALoopbackAddressAndAFolderThatIsNoBake) {
  const fs::path bake = bakeFolder();
  const Exit host = runCli("view '" + bake.string() + "' --host 0.0.0.0");
  EXPECT_EQ(host.code, 2);
  EXPECT_EQ(host.err, "radiosity view: --host: '0.0.0.0' is not a loopback address (DIR is served without a token)\n");
  const Exit port = runCli("view '" + bake.string() + "' --port 70000");
  EXPECT_EQ(port.code, 2);
  EXPECT_NE(port.err.find("--port"), std::string::npos);
  const Exit missing = runCli("view '" + (bake / "nothing").string() + "'");
  EXPECT_EQ(missing.code, 1);
  EXPECT_EQ(missing.err, "radiosity: " + (bake / "nothing").string() + ": no such folder\n");
  const Exit not_bake = runCli("view '" + (bake / "lightmaps").string() + "'");
  EXPECT_EQ(not_bake.code, 1);
  EXPECT_EQ(not_bake.err, "radiosity: " + (bake / "lightmaps").string() + ": not a bake folder (no report.json)\n");
}

// The page and its scripts need no token (a browser's address bar cannot send it); the job's
// artifacts still do, also by a path that climbs out of /v1/viewer/.
TEST(ServeViewer, ThePageNeedsNoTokenTheArtifactsDo) {
  const fs::path root = test::freshTempDir("viewer-serve");
  writeFile(root / "token", "viewer-integration-token-0123456789\n");
  const Child serve({"serve", "--data", (root / "data").string(), "--listen", "127.0.0.1:0", "--token-file",
                     (root / "token").string()});
  httplib::Client client(serve.url());
  const std::string id = "0123456789abcdef0123456789abcdef";

  const auto page = client.Get("/v1/jobs/" + id + "/view");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("viewer.js"), std::string::npos);
  const auto script = client.Get("/v1/viewer/viewer.js");
  ASSERT_TRUE(script);
  EXPECT_EQ(script->status, 200);
  EXPECT_EQ(script->get_header_value("Content-Type"), "text/javascript; charset=utf-8");

  // The job console too; the server's root leads to it.
  const auto console = client.Get("/v1/console");
  ASSERT_TRUE(console);
  EXPECT_EQ(console->status, 200);
  EXPECT_NE(console->body.find("viewer/console.js"), std::string::npos);
  for (const char* file : {"/v1/viewer/console.js", "/v1/viewer/console.css"}) {
    const auto res = client.Get(file);
    ASSERT_TRUE(res) << file;
    EXPECT_EQ(res->status, 200) << file;
  }
  const auto root_page = client.Get("/");
  ASSERT_TRUE(root_page);
  EXPECT_EQ(root_page->status, 302);
  EXPECT_EQ(root_page->get_header_value("Location"), "v1/console");

  for (const std::string& guarded : {"/v1/jobs/" + id + "/artifacts", "/v1/jobs/" + id + "/artifacts/report.json",
                                     "/v1/jobs/" + id, "/v1/jobs/" + id + "/view/x", std::string("/v1/jobs"),
                                     std::string("/v1/console/x")}) {
    const auto res = client.Get(guarded);
    ASSERT_TRUE(res) << guarded;
    EXPECT_EQ(res->status, 401) << guarded;
  }
  const auto climb = client.Get("/v1/viewer/../jobs/" + id + "/artifacts/report.json");
  ASSERT_TRUE(climb);
  EXPECT_EQ(climb->status, 404);
}

}  // namespace
}  // namespace rad
