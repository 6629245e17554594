#pragma once
// An independent reading of a type C table for the tests: the raw table as the file gives it,
// folded by the file's symmetry and interpolated bilinearly by code that shares nothing with
// engine/photometry's expansion and interpolation.
#include "engine/photometry/distribution.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace rad::test {

struct ReferenceTable {
  std::vector<double> c;  // increasing
  std::vector<double> g;  // increasing
  std::vector<std::vector<double>> cd;  // [c][g]
  photometry::Symmetry symmetry = photometry::Symmetry::none;
};

// From the parsed raw table (the numbers as the file lists them). EULUMDAT C90–C270 files list
// C270…C350, C0…C90: those angles are unwrapped to −90…90 so the axis increases.
inline ReferenceTable referenceTable(const photometry::PhotometricData& d) {
  ReferenceTable t;
  t.g = d.vertical_deg;
  t.symmetry = d.symmetry;
  for (size_t h = 0; h < d.horizontal_deg.size(); ++h) {
    double c = d.horizontal_deg[h];
    if (d.symmetry == photometry::Symmetry::bilateral_c90_c270 && d.horizontal_deg.front() > 180.0 && c >= 180.0) c -= 360.0;
    t.c.push_back(c);
    t.cd.push_back(d.candela[h]);
  }
  if (d.symmetry == photometry::Symmetry::none && t.c.back() < 360.0 - 1e-9) {
    t.c.push_back(t.c.front() + 360.0);  // the wrap from the last plane back to C0
    t.cd.push_back(t.cd.front());
  }
  return t;
}

inline double linearIndex(const std::vector<double>& axis, double x, size_t& k) {
  k = 0;
  while (k + 2 < axis.size() && x > axis[k + 1]) ++k;
  return (x - axis[k]) / (axis[k + 1] - axis[k]);
}

// Intensity (cd) at plane C, angle γ from nadir (degrees), 0 outside the measured γ range.
inline double referenceIntensity(const ReferenceTable& t, double c, double gamma) {
  using photometry::Symmetry;
  if (gamma < t.g.front() - 1e-9 || gamma > t.g.back() + 1e-9) return 0.0;
  c = std::fmod(std::fmod(c, 360.0) + 360.0, 360.0);
  switch (t.symmetry) {
    case Symmetry::quadrant:
      c = std::fmod(c, 180.0);
      if (c > 90.0) c = 180.0 - c;
      break;
    case Symmetry::bilateral_c0_c180:
      if (c > 180.0) c = 360.0 - c;
      break;
    case Symmetry::bilateral_c90_c270:
      if (t.c.front() < 0.0) {  // data −90…90: fold the far half onto it
        if (c > 90.0 && c < 270.0) c = 180.0 - c;
        if (c >= 270.0) c -= 360.0;
      } else {                  // data 90…270
        if (c < 90.0) c = 180.0 - c;
        if (c > 270.0) c = 540.0 - c;
      }
      break;
    default: break;
  }
  size_t kg = 0;
  const double tg = std::clamp(linearIndex(t.g, gamma, kg), 0.0, 1.0);
  auto column = [&](size_t i) { return t.cd[i][kg] + tg * (t.cd[i][kg + 1] - t.cd[i][kg]); };
  if (t.symmetry == Symmetry::rotational || t.c.size() == 1) return column(0);
  size_t kc = 0;
  const double tc = std::clamp(linearIndex(t.c, c, kc), 0.0, 1.0);
  return column(kc) + tc * (column(kc + 1) - column(kc));
}

}  // namespace rad::test
