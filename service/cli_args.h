#pragma once
// Splitting a subcommand's arguments into positionals and --flags, and reading flag values.
// Knows nothing about what the flags mean; service/cli.cpp does.
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rad::cli {

// Bad usage (exit code 2). what() is one line without the "radiosity <command>: " prefix.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ParsedArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::string, std::less<>> values;  // flag ("--out") → last value given
  std::vector<std::pair<std::string, std::string>> all;    // every (flag, value), in order
  std::vector<std::string> switches;                       // switches given (no value)
  bool help = false;                                       // -h or --help was given

  std::optional<std::string> value(std::string_view flag) const;
  // Every value of a flag that may be repeated, in order.
  std::vector<std::string> valuesOf(std::string_view flag) const;
  bool has(std::string_view switch_flag) const;
};

// Reads `args` (the arguments after the subcommand). Every flag in `value_flags` takes a value,
// as `--flag VALUE` or `--flag=VALUE`; a flag in `switch_flags` takes none; `--` ends the flags.
// Throws UsageError for an unknown flag or a flag without its value.
ParsedArgs parseArgs(std::span<const std::string> args,
                     std::span<const std::string_view> value_flags,
                     std::span<const std::string_view> switch_flags = {});

// A finite number, the whole text. Throws UsageError "<flag>: '<text>' is not a number".
double parseNumber(std::string_view flag, std::string_view text);

// A size such as 1048576, 512MiB, 2GiB or 1.5G (K, M, G, T are binary multiples, KB, MB, GB,
// TB decimal ones). Throws UsageError "<flag>: ...".
uint64_t parseSize(std::string_view flag, std::string_view text);

}  // namespace rad::cli
