#pragma once
// The subcommands beyond bake and illuminance (service/cli.cpp dispatches to them): the server
// (`serve`) and its client (`submit`, `status`, `fetch`, `cancel`, `list`).
#include "service/cli_args.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace rad::cli {

enum ExitCode : int { kOk = 0, kFailure = 1, kUsage = 2 };

int runServe(std::span<const std::string> args);
int runClient(std::string_view command, std::span<const std::string> args);
bool isClientCommand(std::string_view command);

// A size such as 1048576, 512MiB, 2GiB or 1.5G (K, M, G, T are binary multiples, KB, MB, GB,
// TB decimal ones). Throws UsageError "<flag>: ...".
uint64_t parseSize(std::string_view flag, std::string_view text);

// The bearer token in `file`, without surrounding white space. Throws InputError naming the
// file when it cannot be read or holds nothing.
std::string readTokenFile(const std::filesystem::path& file);

}  // namespace rad::cli
