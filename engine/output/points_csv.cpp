#include "engine/output/points_csv.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <string>
#include <string_view>

namespace rad {
namespace {

constexpr std::array<std::string_view, 6> kHeader{"x", "y", "z", "nx", "ny", "nz"};

std::string_view trimmed(std::string_view text) {
  constexpr std::string_view kSpace = " \t\r\n\f\v";
  const auto first = text.find_first_not_of(kSpace);
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(kSpace);
  return text.substr(first, last - first + 1);
}

std::vector<std::string_view> fieldsOf(std::string_view line) {
  std::vector<std::string_view> fields;
  size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    fields.push_back(trimmed(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

class PointsReader {
 public:
  explicit PointsReader(const std::filesystem::path& path) : path_(path), in_(path) {
    if (!in_) throw InputError(path.string() + ": cannot open points file");
  }

  std::vector<IlluminancePoint> read() {
    readHeader();
    std::vector<IlluminancePoint> points;
    std::string line;
    while (nextLine(line))
      if (!trimmed(line).empty()) points.push_back(pointFrom(line));
    return points;
  }

 private:
  bool nextLine(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++line_number_;
    return true;
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path_.string() + ":" + std::to_string(line_number_) + ": " + what);
  }

  void readHeader() {
    std::string line;
    if (!nextLine(line)) fail("empty file, expected the header x,y,z,nx,ny,nz");
    if (line.starts_with("\xEF\xBB\xBF")) line.erase(0, 3);  // UTF-8 byte order mark
    const auto fields = fieldsOf(line);
    const bool matches = fields.size() == kHeader.size() &&
                         std::equal(fields.begin(), fields.end(), kHeader.begin());
    if (!matches)
      fail("expected the header x,y,z,nx,ny,nz, got '" + std::string(trimmed(line)) + "'");
  }

  double numberFrom(std::string_view field, size_t column) const {
    double value = 0.0;
    const char* end = field.data() + field.size();
    const auto [ptr, ec] = std::from_chars(field.data(), end, value);
    const std::string name(kHeader[column]);
    if (field.empty()) fail(name + ": missing value");
    if (ec != std::errc() || ptr != end)
      fail(name + ": '" + std::string(field) + "' is not a number");
    if (!std::isfinite(value)) fail(name + ": '" + std::string(field) + "' is not finite");
    return value;
  }

  IlluminancePoint pointFrom(std::string_view line) const {
    const auto fields = fieldsOf(line);
    if (fields.size() != kHeader.size())
      fail("expected 6 values (x,y,z,nx,ny,nz), got " + std::to_string(fields.size()));
    std::array<double, 6> v{};
    for (size_t i = 0; i < v.size(); ++i) v[i] = numberFrom(fields[i], i);
    const Vec3 normal{v[3], v[4], v[5]};
    const double length = glm::length(normal);
    if (!(length > 1e-12) || !std::isfinite(length)) fail("the normal (nx,ny,nz) is zero");
    return IlluminancePoint{Vec3{v[0], v[1], v[2]}, normal / length};
  }

  std::filesystem::path path_;
  std::ifstream in_;
  size_t line_number_ = 0;
};

// Shortest text that reads back as the same double.
std::string exact(double value) {
  std::array<char, 32> buffer{};
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return ec == std::errc() ? std::string(buffer.data(), end) : std::string("nan");
}

std::string sixDigits(double value) {
  std::array<char, 32> buffer{};
  const int n = std::snprintf(buffer.data(), buffer.size(), "%.6g", value);
  return std::string(buffer.data(), static_cast<size_t>(std::max(n, 0)));
}

}  // namespace

std::vector<IlluminancePoint> readPointsCsv(const std::filesystem::path& path) {
  return PointsReader(path).read();
}

void writeIlluminanceCsv(std::ostream& out, const std::vector<IlluminancePoint>& points,
                         const std::vector<double>& lux) {
  if (points.size() != lux.size())
    throw std::invalid_argument("writeIlluminanceCsv: " + std::to_string(points.size()) +
                                " points but " + std::to_string(lux.size()) + " values");
  out << "x,y,z,nx,ny,nz,lux\n";
  for (size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    out << exact(p.position.x) << ',' << exact(p.position.y) << ',' << exact(p.position.z) << ','
        << exact(p.normal.x) << ',' << exact(p.normal.y) << ',' << exact(p.normal.z) << ','
        << sixDigits(lux[i]) << '\n';
  }
}

}  // namespace rad
