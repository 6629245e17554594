#pragma once
// `radiosity serve` started as a child process on a free loopback port, for the service tests and
// the HTTP load benchmark: its first stdout line gives the URL; stderr (the JSON log) goes to a file.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace rad::test {

inline std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

struct ServerProcess {
  pid_t pid = -1;
  std::string url;  // http://127.0.0.1:PORT
};

// Runs `program serve --listen 127.0.0.1:0 <args>`; throws std::runtime_error with the log when it
// does not start.
inline ServerProcess startServer(const std::string& program, const std::vector<std::string>& serve_args,
                                 const std::filesystem::path& log) {
  int out[2];
  if (pipe(out) != 0) throw std::runtime_error("pipe");
  std::vector<std::string> args{program, "serve", "--listen", "127.0.0.1:0"};
  args.insert(args.end(), serve_args.begin(), serve_args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ServerProcess server;
  server.pid = fork();
  if (server.pid == 0) {
    dup2(out[1], STDOUT_FILENO);
    const int err = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    dup2(err, STDERR_FILENO);
    close(out[0]);
    execv(program.c_str(), argv.data());
    _exit(127);
  }
  close(out[1]);
  std::string line;
  char c = 0;
  while (read(out[0], &c, 1) == 1 && c != '\n') line += c;
  close(out[0]);
  const std::string prefix = "listening on ";
  if (!line.starts_with(prefix)) throw std::runtime_error("the server did not start: " + line + "\n" + readText(log));
  server.url = line.substr(prefix.size());
  return server;
}

}  // namespace rad::test
