#pragma once
// The numbers of a photometric file as tokens with their line, for both parsers: LM-63 allows
// numbers wrapped across lines any way and separated by blanks or commas.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rad::photometry {

// The text of a photometric file must fit in memory many times over: refuse anything larger.
constexpr size_t kMaxPhotometryBytes = size_t{64} << 20;
// More angles than any goniophotometer measures (0.01° steps over 360° are 36,000).
constexpr long kMaxAngles = 100000;
// Intensities in one table: a 0.1° grid over the whole sphere is 6.5 million. The cap keeps a
// hostile file's table (and its symmetric expansion, up to 4×) to a few hundred MB at most.
constexpr size_t kMaxValues = 10000000;
// Brighter than any searchlight (~1e9 cd): a value above this is a corrupt file, and letting it
// through would overflow the flux integral to infinity.
constexpr double kMaxCandela = 1e12;

std::optional<double> parseNumber(std::string_view text);

class NumberTokens {
 public:
  // Splits `text` at blanks and commas; `first_line` is the line number of its first line.
  NumberTokens(std::string_view text, size_t first_line, std::string file);

  // Numbers left (a counting scan: the text is never held as a token list, so a 64 MiB file
  // costs no more than its own bytes).
  size_t remaining() const;
  size_t line();  // line of the next token (or of the end)
  // The next number, finite. Throws InputError "<file>:<line>: <what>: ..." naming the field.
  double number(const std::string& what);
  // The next number, which must be a whole number in [lo, hi].
  long whole(const std::string& what, long lo, long hi);
  // Throws unless at least `count` numbers remain (checked before anything is allocated).
  void require(size_t count, const std::string& what) const;

 private:
  [[noreturn]] void fail(size_t line, const std::string& what) const;
  void skipSeparators();
  std::string_view text_;
  size_t pos_ = 0;
  size_t line_ = 1;
  std::string file_;
};

}  // namespace rad::photometry
