#include "service/cli_args.h"

#include "service/commands.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>

namespace rad::cli {
namespace {

bool isKnown(std::span<const std::string_view> flags, std::string_view flag) {
  return std::find(flags.begin(), flags.end(), flag) != flags.end();
}

bool looksLikeFlag(std::string_view arg) { return arg.size() > 1 && arg.starts_with('-'); }

}  // namespace

std::optional<std::string> ParsedArgs::value(std::string_view flag) const {
  const auto found = values.find(flag);
  if (found == values.end()) return std::nullopt;
  return found->second;
}

std::vector<std::string> ParsedArgs::valuesOf(std::string_view flag) const {
  std::vector<std::string> found;
  for (const auto& [name, text] : all)
    if (name == flag) found.push_back(text);
  return found;
}

bool ParsedArgs::has(std::string_view switch_flag) const {
  return std::find(switches.begin(), switches.end(), switch_flag) != switches.end();
}

ParsedArgs parseArgs(std::span<const std::string> args,
                     std::span<const std::string_view> value_flags,
                     std::span<const std::string_view> switch_flags) {
  ParsedArgs parsed;
  bool flags_ended = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string_view arg = args[i];
    if (flags_ended || !looksLikeFlag(arg)) {
      parsed.positional.emplace_back(arg);
      continue;
    }
    if (arg == "--") {
      flags_ended = true;
      continue;
    }
    if (arg == "-h" || arg == "--help") {
      parsed.help = true;
      continue;
    }
    const auto equals = arg.find('=');
    const std::string_view flag = arg.substr(0, equals);
    if (isKnown(switch_flags, flag)) {
      if (equals != std::string_view::npos) throw UsageError(std::string(flag) + ": takes no value");
      parsed.switches.emplace_back(flag);
      continue;
    }
    if (!isKnown(value_flags, flag)) throw UsageError("unknown option '" + std::string(flag) + "'");
    std::string value;
    if (equals != std::string_view::npos) {
      value = arg.substr(equals + 1);
    } else {
      if (i + 1 >= args.size()) throw UsageError(std::string(flag) + ": missing value");
      value = args[++i];
    }
    parsed.all.emplace_back(std::string(flag), value);
    parsed.values.insert_or_assign(std::string(flag), std::move(value));
  }
  return parsed;
}

double parseNumber(std::string_view flag, std::string_view text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end)
    throw UsageError(std::string(flag) + ": '" + std::string(text) + "' is not a number");
  if (!std::isfinite(value))
    throw UsageError(std::string(flag) + ": '" + std::string(text) + "' is not finite");
  return value;
}

uint64_t parseSize(std::string_view flag, std::string_view text) {
  size_t digits = 0;
  while (digits < text.size() && (std::isdigit(static_cast<unsigned char>(text[digits])) || text[digits] == '.')) ++digits;
  const double number = parseNumber(flag, text.substr(0, digits));
  const std::string_view unit = text.substr(digits);
  constexpr std::array<std::pair<std::string_view, double>, 15> kUnits{{{"", 1.0},
                                                                        {"B", 1.0},
                                                                        {"K", 1024.0},
                                                                        {"KiB", 1024.0},
                                                                        {"KB", 1e3},
                                                                        {"M", 1048576.0},
                                                                        {"MiB", 1048576.0},
                                                                        {"MB", 1e6},
                                                                        {"G", 1073741824.0},
                                                                        {"GiB", 1073741824.0},
                                                                        {"GB", 1e9},
                                                                        {"T", 1099511627776.0},
                                                                        {"TiB", 1099511627776.0},
                                                                        {"TB", 1e12},
                                                                        {"k", 1024.0}}};
  for (const auto& [name, scale] : kUnits) {
    if (name != unit) continue;
    const double bytes = number * scale;
    if (!(bytes >= 1.0) || bytes > 1e18) throw UsageError(std::string(flag) + ": '" + std::string(text) + "' is out of range");
    return static_cast<uint64_t>(bytes);
  }
  throw UsageError(std::string(flag) + ": '" + std::string(text) +
                   "' is not a size (e.g. 1048576, 512MiB, 2GiB)");
}

bool isClientCommand(std::string_view command) {
  return command == "submit" || command == "status" || command == "fetch" || command == "cancel" || command == "list";
}

bool isHttpCommand(std::string_view command) {
  return command == "serve" || command == "view" || isClientCommand(command);
}

}  // namespace rad::cli
