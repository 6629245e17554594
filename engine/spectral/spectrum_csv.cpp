#include "engine/spectral/spectrum_csv.h"

#include "engine/core/types.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace rad::spectral {
namespace {

constexpr size_t kMaxQuoted = 40;  // a bad field is quoted in the message, cut to this length

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> splitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

// Printable and short, so that a binary file still gives a one-line message.
std::string quoted(std::string_view field) {
  std::string out = "'";
  for (char c : field.substr(0, kMaxQuoted)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  if (field.size() > kMaxQuoted) out += "...";
  return out + "'";
}

bool parsesAsNumber(std::string_view field, double& value) {
  if (field.empty()) return false;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, value);
  return ec == std::errc() && ptr == end;
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : text_(text) { table_.source = source; }

  SpectrumTable parse() {
    if (text_.starts_with("\xEF\xBB\xBF")) text_.remove_prefix(3);  // a UTF-8 byte-order mark
    size_t pos = 0;
    while (pos <= text_.size()) {
      const size_t newline = text_.find('\n', pos);
      const std::string_view line = text_.substr(pos, newline == std::string_view::npos ? std::string_view::npos : newline - pos);
      ++line_;
      readLine(trim(line));
      if (newline == std::string_view::npos) break;
      pos = newline + 1;
    }
    if (table_.wavelengths_nm.empty()) fail("no data rows (expected wavelength_nm,value lines)");
    if (table_.wavelengths_nm.size() < 2) fail("only one data row: a spectrum needs at least two wavelengths");
    return std::move(table_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(table_.source + ": " + what); }
  [[noreturn]] void failLine(const std::string& what) const {
    throw InputError(table_.source + ":" + std::to_string(line_) + ": " + what);
  }

  void readLine(std::string_view line) {
    if (line.empty() || line.front() == '#') return;
    const std::vector<std::string_view> fields = splitFields(line);
    double first = 0.0;
    if (table_.columns.empty() && !parsesAsNumber(fields[0], first)) return readHeader(fields);
    if (table_.columns.empty()) nameColumns(fields.size());
    readRow(fields);
  }

  void readHeader(const std::vector<std::string_view>& fields) {
    if (fields.size() < 2) failLine("the header needs a wavelength column and at least one value column");
    for (size_t i = 1; i < fields.size(); ++i) {
      if (fields[i].empty()) failLine("column " + std::to_string(i + 1) + " of the header has no name");
      table_.columns.emplace_back(fields[i]);
    }
    table_.values.resize(table_.columns.size());
  }

  void nameColumns(size_t fields) {
    if (fields < 2) failLine("expected wavelength_nm,value, got one field");
    for (size_t i = 1; i < fields; ++i) table_.columns.push_back(i == 1 ? "value" : "value" + std::to_string(i));
    table_.values.resize(table_.columns.size());
  }

  double number(std::string_view field, const std::string& what) const {
    double value = 0.0;
    if (!parsesAsNumber(field, value))
      failLine(what + ": " + (field.empty() ? std::string("empty field") : quoted(field) + " is not a number"));
    if (!std::isfinite(value)) failLine(what + ": " + quoted(field) + " is not finite");
    return value;
  }

  void readRow(const std::vector<std::string_view>& fields) {
    if (fields.size() != table_.columns.size() + 1)
      failLine("expected " + std::to_string(table_.columns.size() + 1) + " fields, got " + std::to_string(fields.size()));
    const double nm = number(fields[0], "wavelength");
    if (nm <= 0.0) failLine("wavelength " + quoted(fields[0]) + " must be positive");
    if (!table_.wavelengths_nm.empty() && nm <= table_.wavelengths_nm.back()) {
      std::ostringstream previous;
      previous << table_.wavelengths_nm.back();
      failLine("wavelength " + quoted(fields[0]) + " does not increase (the row before has " + previous.str() +
               " nm): wavelengths must strictly increase");
    }
    table_.wavelengths_nm.push_back(nm);
    table_.lines.push_back(line_);
    for (size_t c = 0; c < table_.columns.size(); ++c) {
      const std::string what = "'" + table_.columns[c] + "'";
      const double v = number(fields[c + 1], what);
      if (v < 0.0) failLine(what + ": " + quoted(fields[c + 1]) + " is negative (power and reflectance are not)");
      table_.values[c].push_back(v);
    }
  }

  std::string_view text_;
  SpectrumTable table_;
  size_t line_ = 0;
};

std::string columnList(const std::vector<std::string>& columns) {
  std::string out;
  for (const auto& c : columns) out += (out.empty() ? "" : ", ") + c;
  return out;
}

}  // namespace

SampledSpectrum SpectrumTable::spectrum(std::string_view column, Outside outside) const {
  if (column.empty()) {
    if (columns.size() != 1)
      throw InputError(source + ": has " + std::to_string(columns.size()) + " value columns (" + columnList(columns) +
                       "): name one as FILE.csv#COLUMN");
    return SampledSpectrum(wavelengths_nm, values[0], outside);
  }
  for (size_t c = 0; c < columns.size(); ++c)
    if (columns[c] == column) return SampledSpectrum(wavelengths_nm, values[c], outside);
  throw InputError(source + ": no column '" + std::string(column) + "' (columns: " + columnList(columns) + ")");
}

SpectrumTable parseSpectrumCsv(std::string_view text, const std::string& source) {
  return Parser(text, source).parse();
}

SpectrumTable readSpectrumCsv(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path.string() + ": is a folder, expected a spectrum file (.csv)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open spectrum file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path.string() + ": cannot read spectrum file");
  return parseSpectrumCsv(text.str(), path.string());
}

}  // namespace rad::spectral
