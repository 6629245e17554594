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

namespace {

bool isSeparator(char c) { return c == ' ' || c == '\t' || c == '\r' || c == ',' || c == '\f' || c == '\v' || c == '\n'; }

}  // namespace

NumberTokens::NumberTokens(std::string_view text, size_t first_line, std::string file)
    : text_(text), line_(first_line), file_(std::move(file)) {}

void NumberTokens::skipSeparators() {
  while (pos_ < text_.size() && isSeparator(text_[pos_])) {
    if (text_[pos_] == '\n') ++line_;
    ++pos_;
  }
}

size_t NumberTokens::remaining() const {
  size_t count = 0;
  bool in_token = false;
  for (size_t i = pos_; i < text_.size(); ++i) {
    const bool sep = isSeparator(text_[i]);
    if (!sep && !in_token) ++count;
    in_token = !sep;
  }
  return count;
}

size_t NumberTokens::line() {
  skipSeparators();
  return line_;
}

void NumberTokens::fail(size_t line, const std::string& what) const {
  throw InputError(file_ + ":" + std::to_string(line) + ": " + what);
}

double NumberTokens::number(const std::string& what) {
  skipSeparators();
  if (pos_ >= text_.size()) throw InputError(file_ + ": " + what + ": the file ends before it");
  const size_t start = pos_;
  while (pos_ < text_.size() && !isSeparator(text_[pos_])) ++pos_;
  const std::string_view token = text_.substr(start, pos_ - start);
  const auto value = parseNumber(token);
  if (!value) {
    std::string shown(token.substr(0, 40));
    for (char& c : shown)
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
    fail(line_, what + ": expected a finite number, got '" + shown + "'");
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
