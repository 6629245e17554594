#pragma once
// References for the spectral tests, computed without the product's spectral code: a plain CSV
// reader (std::getline, std::stod) and trapezoid integrals on the CIE table's own 1 nm grid.
#include "engine/core/types.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace rad::spectral::test {

struct ReferenceTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;

  size_t column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw std::runtime_error("no column " + name);
  }
  // Linear interpolation in column c; outside the rows 0, or the end value when `hold`.
  double at(double nm, size_t c, bool hold) const {
    if (nm < rows.front()[0]) return hold ? rows.front()[c] : 0.0;
    if (nm > rows.back()[0]) return hold ? rows.back()[c] : 0.0;
    for (size_t i = 0; i + 1 < rows.size(); ++i)
      if (nm <= rows[i + 1][0]) {
        const double t = (nm - rows[i][0]) / (rows[i + 1][0] - rows[i][0]);
        return rows[i][c] + t * (rows[i + 1][c] - rows[i][c]);
      }
    return rows.back()[c];
  }
};

inline ReferenceTable readReferenceTable(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  ReferenceTable t;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    if (t.header.empty()) {
      t.header = fields;
      continue;
    }
    std::vector<double> row;
    for (const auto& f : fields) row.push_back(std::stod(f));
    t.rows.push_back(row);
  }
  return t;
}

// ∫ f(λ) (x̄, ȳ, z̄)(λ) dλ, trapezoid rule on the CMF CSV's 1 nm grid.
template <class F>
Vec3 trapezoidCmf(const std::filesystem::path& test_data, F f) {
  const ReferenceTable cmf = readReferenceTable(test_data / "spectra/cie_1931_2deg_cmf.csv");
  Vec3 sum(0.0);
  for (size_t i = 0; i + 1 < cmf.rows.size(); ++i) {
    const auto& a = cmf.rows[i];
    const auto& b = cmf.rows[i + 1];
    const double h = b[0] - a[0], fa = f(a[0]), fb = f(b[0]);
    sum += 0.5 * h * (fa * Vec3(a[1], a[2], a[3]) + fb * Vec3(b[1], b[2], b[3]));
  }
  return sum;
}

}  // namespace rad::spectral::test
