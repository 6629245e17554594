// runHttpCommand in radiosity: the process becomes radiosity-http, found beside this program,
// with the same command and arguments (service/commands.h says why).
#include "service/commands.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace rad::cli {

int runHttpCommand(std::string_view command, std::span<const std::string> args) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the radiosity executable (/proc/self/exe)");
  const std::string program = (self.parent_path() / kHttpProgram).string();
  std::vector<std::string> words{program, std::string(command)};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  ::execv(program.c_str(), argv.data());
  throw std::runtime_error("cannot run " + program + " (" + std::strerror(errno) + "): the '" + std::string(command) +
                           "' command is in that program, installed beside radiosity");
}

}  // namespace rad::cli
