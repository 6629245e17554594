// LM-63 in one pass: identifier, keyword lines up to TILT=, then a stream of numbers that a
// file may wrap across lines any way and separate with blanks or commas.
#include "engine/photometry/ies.h"

#include "engine/core/safe_path.h"
#include "engine/photometry/header_text.h"
#include "engine/photometry/number_tokens.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace rad::photometry {
namespace {

namespace fs = std::filesystem;

constexpr long kMaxTiltAngles = 10000;
constexpr double kFeet = 0.3048;

struct Lines {
  std::vector<std::string_view> lines;
  std::vector<size_t> offsets;  // byte offset of each line in the text
};

Lines splitLines(std::string_view text) {
  Lines out;
  size_t start = 0;
  for (size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == '\n') {
      std::string_view line = text.substr(start, i - start);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      out.lines.push_back(line);
      out.offsets.push_back(start);
      start = i + 1;
    }
  }
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string printable(std::string_view s) { return headerText(s); }

std::optional<FileFormat> identifierFormat(std::string_view first) {
  const std::string_view id = trim(first);
  if (id.starts_with("IESNA:LM-63-1995") || id == "IESNA95") return FileFormat::lm63_1995;
  if (id.starts_with("IESNA:LM-63-2002")) return FileFormat::lm63_2002;
  if (id.starts_with("IES:LM-63-2019") || id.starts_with("IESNA:LM-63-2019")) return FileFormat::lm63_2019;
  if (id.starts_with("IESNA91") || id.starts_with("IESNA:LM-63-1991")) return FileFormat::lm63_1991;
  return std::nullopt;
}

// "TILT=..." (blanks allowed before '='); a 1986 label line may start with the word "TILTED".
bool isTiltLine(std::string_view line) {
  if (!line.starts_with("TILT")) return false;
  return trim(line.substr(4)).starts_with('=');
}

class IesParser {
 public:
  IesParser(std::string_view text, const fs::path& path) : text_(text), path_(path), file_(path.string()) {}

  PhotometricDistribution parse() {
    if (text_.size() > kMaxPhotometryBytes) fail("file", "is larger than 64 MiB");
    if (text_.starts_with("\xEF\xBB\xBF")) text_.remove_prefix(3);
    const Lines lines = splitLines(text_);
    size_t i = 0;
    if (const auto f = identifierFormat(lines.lines[0])) {
      data_.format = *f;
      i = 1;
    } else {
      data_.format = FileFormat::lm63_1986;
    }
    for (; i < lines.lines.size(); ++i) {
      const std::string_view line = trim(lines.lines[i]);
      if (isTiltLine(line)) break;
      readHeaderLine(line, i + 1);
    }
    if (i >= lines.lines.size()) fail("TILT", "no TILT= line: not an IES LM-63 file");
    const std::string_view tilt_line = trim(lines.lines[i]);
    const size_t eq = tilt_line.find('=');
    if (eq == std::string_view::npos) failAt(i + 1, "TILT", "expected TILT=NONE, TILT=INCLUDE or TILT=<file>");
    const std::string tilt(trim(tilt_line.substr(eq + 1)));
    const size_t rest = i + 1 < lines.lines.size() ? lines.offsets[i + 1] : text_.size();
    NumberTokens numbers(text_.substr(rest), i + 2, file_);
    if (tilt == "INCLUDE") {
      data_.tilt = readTilt(numbers, "INCLUDE");
    } else if (tilt != "NONE") {
      data_.tilt = readTiltFile(tilt, i + 1);
    }
    readPhotometry(numbers);
    return PhotometricDistribution(std::move(data_));
  }

 private:
  [[noreturn]] void fail(const std::string& element, const std::string& what) const {
    throw InputError(file_ + ": " + element + ": " + what);
  }
  [[noreturn]] void failAt(size_t line, const std::string& element, const std::string& what) const {
    throw InputError(file_ + ":" + std::to_string(line) + ": " + element + ": " + what);
  }

  void readHeaderLine(std::string_view line, size_t number) {
    if (line.starts_with('[')) {
      const size_t close = line.find(']');
      if (close == std::string_view::npos) failAt(number, "keyword", "'[' without ']'");
      const std::string key(line.substr(1, close - 1));
      const std::string value = printable(trim(line.substr(close + 1)));
      if (key == "MORE" && !data_.header.empty()) {
        data_.header.back().second += (data_.header.back().second.empty() ? "" : " ") + value;
        return;
      }
      data_.header.emplace_back(printable(key), value);
      return;
    }
    // 1986 and 1991 files (and some later ones) carry free label lines.
    if (!line.empty()) data_.header.emplace_back("label", printable(line));
  }

  TiltTable readTilt(NumberTokens& n, std::string source) {
    TiltTable t;
    t.source = std::move(source);
    t.lamp_geometry = static_cast<int>(n.whole("TILT lamp-to-luminaire geometry", 1, 3));
    const long count = n.whole("TILT number of angles", 1, kMaxTiltAngles);
    n.require(2 * static_cast<size_t>(count), "TILT angles and multiplying factors");
    for (long k = 0; k < count; ++k) t.angles_deg.push_back(n.number("TILT angle " + std::to_string(k + 1)));
    for (long k = 0; k < count; ++k) {
      const double f = n.number("TILT multiplying factor " + std::to_string(k + 1));
      // A lamp's output changes by tens of percent with its tilt: factors past 100 are corrupt.
      if (f < 0.0 || f > 100.0) fail("TILT", "multiplying factor " + std::to_string(k + 1) + " must be within 0 to 100");
      t.factors.push_back(f);
    }
    for (long k = 1; k < count; ++k)
      if (!(t.angles_deg[k] > t.angles_deg[k - 1])) fail("TILT", "angles must increase");
    return t;
  }

  TiltTable readTiltFile(const std::string& name, size_t line) {
    if (const auto why = referenceEscape(name)) failAt(line, "TILT", "file \"" + printable(name) + "\" " + *why);
    std::error_code ec;
    const fs::path folder = fs::weakly_canonical(fs::absolute(path_), ec).parent_path();
    const fs::path tilt_path = folder / name;
    if (!fs::is_regular_file(tilt_path, ec)) failAt(line, "TILT", "file \"" + printable(name) + "\" does not exist beside the IES file");
    if (!isInsideFolder(folder, tilt_path)) failAt(line, "TILT", "file \"" + printable(name) + "\" resolves outside the IES file's folder");
    if (fs::file_size(tilt_path, ec) > kMaxPhotometryBytes) failAt(line, "TILT", "file is larger than 64 MiB");
    std::ifstream in(tilt_path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    const std::string content = text.str();
    NumberTokens numbers(content, 1, tilt_path.string());
    return readTilt(numbers, printable(name));
  }

  void readPhotometry(NumberTokens& n) {
    const long lamps = n.whole("number of lamps", 0, 1000000);
    const double lumens_per_lamp = n.number("lumens per lamp");
    const double candela_multiplier = n.number("candela multiplier");
    const long nv = n.whole("number of vertical angles", 2, kMaxAngles);
    const long nh = n.whole("number of horizontal angles", 1, kMaxAngles);
    const long type = n.whole("photometric type", 1, 3);
    const long units = n.whole("units type", 1, 2);
    Vec3 size;
    size.x = n.number("width");
    size.y = n.number("length");
    size.z = n.number("height");
    const double ballast = n.number("ballast factor");
    const double ballast_lamp = n.number(data_.format <= FileFormat::lm63_1991 ? "ballast-lamp photometric factor"
                                                                                : "future use / file generation type");
    data_.input_watts = n.number("input watts");
    if (!(candela_multiplier > 0.0)) fail("candela multiplier", "must be positive");
    if (!(ballast > 0.0)) fail("ballast factor", "must be positive");
    // 1986 and 1991 files have a ballast-lamp factor here; 1995 and 2002 reserve the field
    // ("future use") and 2019 stores the file generation type there: only the old ones scale.
    const bool old = data_.format == FileFormat::lm63_1986 || data_.format == FileFormat::lm63_1991;
    if (old && !(ballast_lamp > 0.0)) fail("ballast-lamp photometric factor", "must be positive");
    data_.multiplier = candela_multiplier * ballast * (old ? ballast_lamp : 1.0);
    data_.size_m = size * (units == 1 ? kFeet : 1.0);
    data_.absolute = lumens_per_lamp < 0.0;
    if (!data_.absolute) {
      data_.lamp_lumens = static_cast<double>(lamps) * lumens_per_lamp;
      data_.stated_lumens = data_.lamp_lumens * data_.multiplier;
    }
    data_.type = type == 1 ? PhotometricType::c : type == 2 ? PhotometricType::b : PhotometricType::a;

    const auto angles = static_cast<size_t>(nv + nh);
    const auto values = static_cast<size_t>(nv) * static_cast<size_t>(nh);
    if (values > kMaxValues)
      fail("angles", std::to_string(nv) + " vertical × " + std::to_string(nh) + " horizontal is more than 10 million values");
    n.require(angles + values, "angles and candela values (" + std::to_string(nv) + " vertical × " +
                                   std::to_string(nh) + " horizontal)");
    data_.vertical_deg = readAngles(n, nv, "vertical angle");
    data_.horizontal_deg = readAngles(n, nh, "horizontal angle");
    data_.candela.assign(static_cast<size_t>(nh), std::vector<double>(static_cast<size_t>(nv)));
    for (long h = 0; h < nh; ++h)
      for (long v = 0; v < nv; ++v) {
        const std::string what = "candela value " + std::to_string(v + 1) + " of horizontal angle " + std::to_string(h + 1);
        const size_t line = n.line();
        const double cd = n.number(what);
        if (cd < 0.0) failAt(line, what, "is negative");
        data_.candela[h][v] = cd * data_.multiplier;
        if (!(data_.candela[h][v] <= kMaxCandela)) failAt(line, what, "exceeds 1e12 cd after the multipliers");
      }
    checkRanges();
  }

  std::vector<double> readAngles(NumberTokens& n, long count, const std::string& what) {
    std::vector<double> out;
    out.reserve(static_cast<size_t>(count));
    for (long k = 0; k < count; ++k) {
      const size_t line = n.line();
      out.push_back(n.number(what + " " + std::to_string(k + 1)));
      if (k > 0 && !(out[k] > out[k - 1])) failAt(line, what + " " + std::to_string(k + 1), "angles must increase");
    }
    return out;
  }

  void checkRanges() {
    const auto& v = data_.vertical_deg;
    const auto& h = data_.horizontal_deg;
    auto near = [](double a, double b) { return std::abs(a - b) < 1e-6; };
    if (data_.type == PhotometricType::c) {
      if (v.front() < -1e-9 || v.back() > 180.0 + 1e-9) fail("vertical angles", "type C needs them within 0-180");
      if (h.size() == 1) {
        if (!near(h.front(), 0.0)) fail("horizontal angles", "a single plane must be at 0");
        data_.symmetry = Symmetry::rotational;
      } else if (near(h.front(), 0.0) && near(h.back(), 90.0)) {
        data_.symmetry = Symmetry::quadrant;
      } else if (near(h.front(), 0.0) && near(h.back(), 180.0)) {
        data_.symmetry = Symmetry::bilateral_c0_c180;
      } else if (near(h.front(), 90.0) && near(h.back(), 270.0)) {
        data_.symmetry = Symmetry::bilateral_c90_c270;
      } else if (near(h.front(), 0.0) && near(h.back(), 360.0)) {
        data_.symmetry = Symmetry::none;
      } else {
        fail("horizontal angles", "type C planes " + std::to_string(h.front()) + " to " + std::to_string(h.back()) +
                                      " are none of LM-63's (0, 0-90, 0-180, 90-270, 0-360)");
      }
      return;
    }
    if (v.front() < -90.0 - 1e-9 || v.back() > 90.0 + 1e-9) fail("vertical angles", "types A and B need them within -90 to 90");
    if (!near(h.back(), 90.0) || !(near(h.front(), 0.0) || near(h.front(), -90.0)))
      fail("horizontal angles", "types A and B need them from -90 (or 0, laterally symmetric) to 90");
    data_.symmetry = near(h.front(), 0.0) ? Symmetry::lateral : Symmetry::none;
  }

  std::string_view text_;
  const fs::path& path_;
  std::string file_;
  PhotometricData data_;
};

}  // namespace

PhotometricDistribution parseIes(std::string_view text, const std::filesystem::path& file) {
  return IesParser(text, file).parse();
}

}  // namespace rad::photometry
