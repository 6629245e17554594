// runHttpCommand in radiosity-http: the commands themselves (service/commands.h).
#include "service/commands.h"

namespace rad::cli {

int runHttpCommand(std::string_view command, std::span<const std::string> args) {
  return command == "serve" ? runServe(args) : runClient(command, args);
}

}  // namespace rad::cli
