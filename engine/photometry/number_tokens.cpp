#include "engine/photometry/number_tokens.h"

#include "engine/core/types.h"

#include <charconv>
#include <cmath>

namespace rad::photometry {

std::optional<double> parseNumber(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

NumberTokens::NumberTokens(std::string_view text, size_t first_line, std::string file)
    : file_(std::move(file)) {
  size_t line = first_line;
  size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r' || c == ',' || c == '\f' || c == '\v') {
      ++i;
      continue;
    }
    const size_t start = i;
    while (i < text.size() && text[i] != '\n' && text[i] != ' ' && text[i] != '\t' && text[i] != '\r' &&
           text[i] != ',' && text[i] != '\f' && text[i] != '\v')
      ++i;
    tokens_.push_back({text.substr(start, i - start), line});
  }
}

size_t NumberTokens::line() const {
  if (next_ < tokens_.size()) return tokens_[next_].line;
  return tokens_.empty() ? 0 : tokens_.back().line;
}

void NumberTokens::fail(size_t line, const std::string& what) const {
  throw InputError(file_ + ":" + std::to_string(line) + ": " + what);
}

double NumberTokens::number(const std::string& what) {
  if (next_ >= tokens_.size()) throw InputError(file_ + ": " + what + ": the file ends before it");
  const Token& t = tokens_[next_++];
  const auto value = parseNumber(t.text);
  if (!value) {
    std::string shown(t.text.substr(0, 40));
    for (char& c : shown)
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
    fail(t.line, what + ": expected a finite number, got '" + shown + "'");
  }
  return *value;
}

long NumberTokens::whole(const std::string& what, long lo, long hi) {
  const size_t at = line();
  const double v = number(what);
  if (std::floor(v) != v || v < static_cast<double>(lo) || v > static_cast<double>(hi))
    fail(at, what + ": must be a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) +
                 ", got " + std::to_string(v));
  return static_cast<long>(v);
}

void NumberTokens::require(size_t count, const std::string& what) const {
  if (remaining() < count)
    throw InputError(file_ + ": " + what + ": needs " + std::to_string(count) + " numbers, the file has " +
                     std::to_string(remaining()) + " left");
}

}  // namespace rad::photometry
