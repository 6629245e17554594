#pragma once
// Splitting a subcommand's arguments into positionals and --flags, and reading flag values.
// Knows nothing about what the flags mean; service/cli.cpp does.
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
  std::vector<std::pair<std::string, std::string>> given;   // every flag and value, in order
  std::vector<std::string> switches;                       // flags without a value ("--json")
  bool help = false;                                       // -h or --help was given

  std::optional<std::string> value(std::string_view flag) const;
  // Every value a repeatable flag (--light) was given, in order.
  std::vector<std::string> allValues(std::string_view flag) const;
  bool has(std::string_view switch_flag) const;
};

// Reads `args` (the arguments after the subcommand). Every flag in `value_flags` takes a value,
// as `--flag VALUE` or `--flag=VALUE`; those in `switch_flags` take none; `--` ends the flags.
// Throws UsageError for an unknown flag or a flag without its value.
ParsedArgs parseArgs(std::span<const std::string> args,
                     std::span<const std::string_view> value_flags,
                     std::span<const std::string_view> switch_flags = {});

// A finite number, the whole text. Throws UsageError "<flag>: '<text>' is not a number".
double parseNumber(std::string_view flag, std::string_view text);

}  // namespace rad::cli
