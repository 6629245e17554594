// EULUMDAT: one field a line up to the direct ratios, then numbers. The lines from there on are
// read as a stream of numbers, so a file that puts several on a line still reads.
#include "engine/photometry/eulumdat.h"

#include "engine/photometry/header_text.h"
#include "engine/photometry/number_tokens.h"

#include <algorithm>
#include <cmath>

namespace rad::photometry {
namespace {

constexpr long kMaxLampSets = 20;  // the format's own limit
constexpr int kDirectRatios = 10;

std::string printable(std::string_view s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  return headerText(s);
}

class LdtParser {
 public:
  LdtParser(std::string_view text, std::string file) : text_(text), file_(std::move(file)) {}

  PhotometricDistribution parse() {
    if (text_.size() > kMaxPhotometryBytes) throw InputError(file_ + ": file: is larger than 64 MiB");
    if (text_.starts_with("\xEF\xBB\xBF")) text_.remove_prefix(3);
    data_.format = FileFormat::eulumdat;
    data_.type = PhotometricType::c;
    header("company", text());
    const long ityp = whole("Ityp (type indicator)", 0, 3);
    const long isym = whole("Isym (symmetry indicator)", 0, 4);
    const long mc = whole("Mc (number of C-planes)", 1, kMaxAngles);
    const double dc = number("Dc (distance between C-planes)");
    const long ng = whole("Ng (intensities per C-plane)", 2, kMaxAngles);
    const double dg = number("Dg (distance between intensities)");
    header("type indicator", std::to_string(ityp));
    header("symmetry indicator", std::to_string(isym));
    header("C-planes", std::to_string(mc) + " every " + shortNumber(dc) + " deg");
    header("gamma angles", std::to_string(ng) + " every " + shortNumber(dg) + " deg");
    for (const char* field : {"measurement report", "luminaire name", "luminaire number", "file name", "date/user"})
      header(field, text());
    const char* sizes[] = {"luminaire length/diameter mm", "luminaire width mm", "luminaire height mm",
                           "luminous area length/diameter mm", "luminous area width mm", "luminous area height C0 mm",
                           "luminous area height C90 mm", "luminous area height C180 mm", "luminous area height C270 mm"};
    std::vector<double> dims;
    for (const char* s : sizes) {
      dims.push_back(number(s));
      header(s, shortNumber(dims.back()));
    }
    data_.size_m = Vec3(dims[4] > 0.0 ? dims[4] : dims[3], dims[3], dims[5]) * 1e-3;
    const double dff = number("DFF (downward flux fraction %)");
    const double lorl = number("LORL (light output ratio %)");
    const double cfli = number("CFLI (conversion factor for intensities)");
    const double tilt = number("tilt during measurement");
    header("DFF %", shortNumber(dff));
    header("LORL %", shortNumber(lorl));
    header("CFLI", shortNumber(cfli));
    header("tilt deg", shortNumber(tilt));
    if (lorl < 0.0) fail(line_ - 1, "LORL", "is negative");
    if (!(cfli > 0.0)) fail(line_ - 1, "CFLI", "must be positive");
    const double flux = readLampSets();
    for (int k = 0; k < kDirectRatios; ++k) number("DR (direct ratio) " + std::to_string(k + 1));
    if (!(flux > 0.0)) throw InputError(file_ + ": lamp flux: is " + shortNumber(flux) + ", cd/klm cannot become cd");
    data_.multiplier = flux / 1000.0 * cfli;
    data_.lamp_lumens = data_.absolute ? 0.0 : flux;
    data_.stated_lumens = flux * lorl / 100.0 * cfli;
    readTable(isym, mc, ng);
    return PhotometricDistribution(std::move(data_));
  }

 private:
  [[noreturn]] void fail(size_t line, const std::string& element, const std::string& what) const {
    throw InputError(file_ + ":" + std::to_string(line) + ": " + element + ": " + what);
  }

  static std::string shortNumber(double v) {
    std::string s = std::to_string(v);
    while (s.find('.') != std::string::npos && (s.back() == '0' || s.back() == '.')) {
      const bool dot = s.back() == '.';
      s.pop_back();
      if (dot) break;
    }
    return s;
  }

  void header(const std::string& key, const std::string& value) { data_.header.emplace_back(key, value); }

  std::string_view nextLine(const std::string& what) {
    if (pos_ > text_.size() || (pos_ == text_.size() && line_ > 1))
      throw InputError(file_ + ": " + what + ": the file ends before it (line " + std::to_string(line_) + ")");
    const size_t end = std::min(text_.find('\n', pos_), text_.size());
    std::string_view line = text_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ++line_;
    return line;
  }

  std::string text() { return printable(nextLine("text field")); }

  double number(const std::string& what) {
    const size_t at = line_;
    std::string value = printable(nextLine(what));
    // Files written with a decimal comma exist; one number a line makes the comma unambiguous.
    std::replace(value.begin(), value.end(), ',', '.');
    const auto v = parseNumber(value);
    if (!v) fail(at, what, "expected a finite number, got '" + value.substr(0, 40) + "'");
    return *v;
  }

  long whole(const std::string& what, long lo, long hi) {
    const size_t at = line_;
    const double v = number(what);
    if (std::floor(v) != v || v < static_cast<double>(lo) || v > static_cast<double>(hi))
      fail(at, what, "must be a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got " +
                         shortNumber(v));
    return static_cast<long>(v);
  }

  // Sum of every set's flux; the sign of a set's lamp count marks absolute photometry.
  double readLampSets() {
    const long sets = whole("n (number of lamp sets)", 1, kMaxLampSets);
    double flux = 0.0;
    for (long s = 0; s < sets; ++s) {
      const std::string set = "lamp set " + std::to_string(s + 1) + ": ";
      const long count = whole(set + "number of lamps", -1000000, 1000000);
      if (count < 0) data_.absolute = true;
      const std::string type = text();
      const double lumens = number(set + "total luminous flux");
      const std::string colour = text();
      const std::string cri = text();
      const double watts = number(set + "wattage");
      if (lumens < 0.0) fail(line_ - 4, set + "total luminous flux", "is negative");
      flux += lumens;
      data_.input_watts += watts;
      header(set + "lamps", std::to_string(count) + " × " + type);
      header(set + "flux lm", shortNumber(lumens));
      header(set + "colour", colour);
      header(set + "CRI", cri);
      header(set + "wattage W", shortNumber(watts));
    }
    return flux;
  }

  void readTable(long isym, long mc, long ng) {
    const size_t first_c = isym == 3 ? static_cast<size_t>(3 * mc / 4) : 0;
    const size_t planes = isym == 0 ? static_cast<size_t>(mc) : isym == 1 ? 1
                        : isym == 4 ? static_cast<size_t>(mc / 4 + 1) : static_cast<size_t>(mc / 2 + 1);
    if ((isym == 2 && mc % 2 != 0) || ((isym == 3 || isym == 4) && mc % 4 != 0))
      throw InputError(file_ + ": Mc: " + std::to_string(mc) + " C-planes cannot carry symmetry indicator " +
                       std::to_string(isym));
    if (planes * static_cast<size_t>(ng) > kMaxValues)
      throw InputError(file_ + ": Ng: " + std::to_string(planes) + " C-planes × " + std::to_string(ng) +
                       " intensities is more than 10 million values");
    NumberTokens n(text_.substr(std::min(pos_, text_.size())), line_, file_);
    n.require(static_cast<size_t>(mc + ng) + planes * static_cast<size_t>(ng),
              "C angles, gamma angles and intensities");
    std::vector<double> c(static_cast<size_t>(mc));
    for (size_t k = 0; k < c.size(); ++k) {
      const size_t at = n.line();
      c[k] = n.number("C angle " + std::to_string(k + 1));
      if (c[k] < 0.0 || c[k] >= 360.0 || (k > 0 && !(c[k] > c[k - 1])))
        fail(at, "C angle " + std::to_string(k + 1), "C angles must increase within 0 to 360");
    }
    data_.vertical_deg.resize(static_cast<size_t>(ng));
    for (size_t k = 0; k < data_.vertical_deg.size(); ++k) {
      const size_t at = n.line();
      const double g = n.number("gamma angle " + std::to_string(k + 1));
      if (g < 0.0 || g > 180.0 || (k > 0 && !(g > data_.vertical_deg[k - 1])))
        fail(at, "gamma angle " + std::to_string(k + 1), "gamma angles must increase within 0 to 180");
      data_.vertical_deg[k] = g;
    }
    checkSymmetryPlanes(isym, c);
    data_.symmetry = isym == 0 ? Symmetry::none : isym == 1 ? Symmetry::rotational
                   : isym == 2 ? Symmetry::bilateral_c0_c180 : isym == 3 ? Symmetry::bilateral_c90_c270
                   : Symmetry::quadrant;
    for (size_t p = 0; p < planes; ++p) {
      const double angle = isym == 1 ? 0.0 : c[(first_c + p) % c.size()];
      data_.horizontal_deg.push_back(angle);
      std::vector<double> column(static_cast<size_t>(ng));
      for (size_t k = 0; k < column.size(); ++k) {
        const size_t at = n.line();
        const std::string what = "intensity " + std::to_string(k + 1) + " of C-plane " + std::to_string(p + 1);
        const double v = n.number(what);
        if (v < 0.0) fail(at, what, "is negative");
        column[k] = v * data_.multiplier;
        if (!(column[k] <= kMaxCandela)) fail(at, what, "exceeds 1e12 cd after conversion");
      }
      data_.candela.push_back(std::move(column));
    }
  }

  // The planes a symmetry's data starts and ends on must be where the format puts them.
  void checkSymmetryPlanes(long isym, const std::vector<double>& c) const {
    auto expect = [&](size_t index, double angle) {
      if (index >= c.size() || std::abs(c[index] - angle) > 1e-6)
        throw InputError(file_ + ": C angles: symmetry indicator " + std::to_string(isym) + " needs C-plane " +
                         std::to_string(index + 1) + " at " + shortNumber(angle) + " deg");
    };
    const size_t mc = c.size();
    if (isym == 0 || isym == 2 || isym == 4) expect(0, 0.0);
    if (isym == 2) expect(mc / 2, 180.0);
    if (isym == 3) {
      expect(3 * mc / 4, 270.0);
      expect(mc / 4, 90.0);
    }
    if (isym == 4) expect(mc / 4, 90.0);
  }

  std::string_view text_;
  std::string file_;
  size_t pos_ = 0;
  size_t line_ = 1;
  PhotometricData data_;
};

}  // namespace

PhotometricDistribution parseEulumdat(std::string_view text, const std::filesystem::path& file) {
  return LdtParser(text, file.string()).parse();
}

}  // namespace rad::photometry
