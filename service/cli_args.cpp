#include "service/cli_args.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace rad::cli {
namespace {

bool isKnown(std::span<const std::string_view> flags, std::string_view flag) {
  return std::find(flags.begin(), flags.end(), flag) != flags.end();
}

bool looksLikeFlag(std::string_view arg) { return arg.size() > 1 && arg.starts_with('-'); }

}  // namespace

std::vector<std::string> ParsedArgs::allValues(std::string_view flag) const {
  std::vector<std::string> out;
  for (const auto& [f, v] : given)
    if (f == flag) out.push_back(v);
  return out;
}

bool ParsedArgs::has(std::string_view switch_flag) const {
  return std::find(switches.begin(), switches.end(), switch_flag) != switches.end();
}

std::optional<std::string> ParsedArgs::value(std::string_view flag) const {
  const auto found = values.find(flag);
  if (found == values.end()) return std::nullopt;
  return found->second;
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
    if (isKnown(switch_flags, arg)) {
      parsed.switches.emplace_back(arg);
      continue;
    }
    const auto equals = arg.find('=');
    const std::string_view flag = arg.substr(0, equals);
    if (!isKnown(value_flags, flag)) throw UsageError("unknown option '" + std::string(flag) + "'");
    if (equals != std::string_view::npos) {
      parsed.values.insert_or_assign(std::string(flag), std::string(arg.substr(equals + 1)));
      parsed.given.emplace_back(std::string(flag), std::string(arg.substr(equals + 1)));
      continue;
    }
    if (i + 1 >= args.size()) throw UsageError(std::string(flag) + ": missing value");
    parsed.values.insert_or_assign(std::string(flag), args[++i]);
    parsed.given.emplace_back(std::string(flag), args[i]);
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

}  // namespace rad::cli
