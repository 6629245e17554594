// runHttpCommand in radiosity-http: the commands themselves (service/commands.h).
#include "service/commands.h"

namespace rad::cli {

int runHttpCommand(std::string_view command, std::span<const std::string> args) {
  if (command == "serve") return runServe(args);
  if (command == "view") return runView(args);
  return runClient(command, args);
}

}  // namespace rad::cli
