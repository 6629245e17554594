#pragma once
// The subcommands beyond bake and illuminance (service/cli.cpp dispatches to them): the server
// (`serve`), its client (`submit`, `status`, `fetch`, `cancel`, `list`) and the viewer (`view`).
#include "service/cli_args.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace rad::cli {

enum ExitCode : int { kOk = 0, kFailure = 1, kUsage = 2 };

// `serve`, `view` and the client commands: they need cpp-httplib, and through it OpenSSL, which cost
// every process that loads them about 3.5 MiB of resident memory, so they live in their own
// program, radiosity-http, beside radiosity. runHttpCommand runs them: in radiosity-http itself
// (http_in_process.cpp), or from radiosity by replacing the process with radiosity-http, same
// arguments, same process id (http_exec.cpp).
bool isHttpCommand(std::string_view command);
int runHttpCommand(std::string_view command, std::span<const std::string> args);
inline constexpr const char* kHttpProgram = "radiosity-http";

int runServe(std::span<const std::string> args);
int runView(std::span<const std::string> args);
int runClient(std::string_view command, std::span<const std::string> args);
bool isClientCommand(std::string_view command);

// The bearer token in `file`, without surrounding white space. Throws InputError naming the
// file when it cannot be read or holds nothing.
std::string readTokenFile(const std::filesystem::path& file);

}  // namespace rad::cli
