// IES LM-63 and EULUMDAT parsing and the distribution built from them, against integrals and
// tables computed here independently, files rewritten here without their symmetry, and bad
// input of every kind.
#include "engine/photometry/eulumdat.h"
#include "engine/photometry/header_text.h"
#include "engine/photometry/ies.h"
#include "engine/photometry/photometry_file.h"
#include "tests/engine/photometry_reference.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <sstream>

namespace rad {
namespace {

namespace fs = std::filesystem;
using photometry::loadPhotometry;
using photometry::parseEulumdat;
using photometry::parseIes;
using photometry::PhotometricDistribution;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

std::vector<fs::path> photometryFiles() {
  std::set<fs::path> files;
  for (const char* dir : {"photometry/ies", "photometry/ldt"})
    for (const auto& e : fs::directory_iterator(test::testData() / dir)) files.insert(e.path());
  return {files.begin(), files.end()};
}

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// ∫ I dω by the midpoint rule on a 0.25° grid over the whole sphere, I from the independent
// lookup: a check of the product's closed-form integral of the same interpolant.
double referenceLumens(const photometry::PhotometricData& d) {
  const test::ReferenceTable t = test::referenceTable(d);
  const int nc = 1440, ng = 720;
  double sum = 0.0;
  for (int i = 0; i < ng; ++i) {
    const double g0 = 180.0 * i / ng, g1 = 180.0 * (i + 1) / ng;
    const double band = (std::cos(g0 * kDeg) - std::cos(g1 * kDeg)) * 2.0 * kPi / nc;
    for (int j = 0; j < nc; ++j) sum += band * test::referenceIntensity(t, 360.0 * (j + 0.5) / nc, 0.5 * (g0 + g1));
  }
  return sum;
}

// Integral over the header's lumens, for files whose header does not describe their table.
// Relative IES photometry states lamp lumens; the table integrates to the luminaire's flux,
// LOR × lamp lumens, and a passive luminaire has LOR ≤ 1. EULUMDAT states lamp flux and LORL,
// so the table must integrate to flux × LORL.
const std::map<std::string, std::pair<double, const char*>> kInconsistentHeaders = {
    {"lm63-1995_relative_photometry.ies", {1.8090, "dummy test file: 500 lm lamp, table integrates to 904.5 lm (LOR 1.81 > 1)"}},
    {"lm63-1995_relative_photometry_with_multiplier.ies", {1.8090, "the same table × 1.5 against 500 lm × 1.5"}},
    {"mgf_dll.ies", {1.2558, "hand-entered report: 1000 lm lamp but 1255.8 lm out (LOR 1.26 > 1)"}},
    {"mgf_rs4gn.ies", {1.0261, "'4 LAMP TROFFER' whose header says 3 lamps × 2850 lm; with 4 lamps LOR = 0.770 like rs2gn/rs3gn"}},
    {"absolute.ldt", {0.9045, "dummy: luminaire flux 500 lm, LORL 100%, table integrates to 452.3 lm"}},
    {"metadata.ldt", {0.9045, "same table as absolute.ldt"}},
    {"multiple_lamp_sets.ldt", {0.9045, "3 sets, 2200 lm, LORL 100%, table integrates to 1990 lm"}},
    {"no_symmetry.ldt", {3.7220, "dummy: 1000 lm stated, 3722 lm in the table"}},
    {"rectangular_luminaire_rectangular_luminous_opening.ldt", {0.9045, "same table as absolute.ldt"}},
    {"rectangular_luminaire_rectangular_luminous_opening_with_heights.ldt", {0.9045, "same table as absolute.ldt"}},
    {"rectangular_luminaire_round_luminous_opening.ldt", {0.9045, "same table as absolute.ldt"}},
    {"rectangular_luminaire_round_luminous_opening_with_heights.ldt", {0.9045, "same table as absolute.ldt"}},
    {"relative.ldt", {0.9045, "same table as absolute.ldt"}},
    {"round_luminaire_rectangular_luminous_opening.ldt", {0.9045, "same table as absolute.ldt"}},
    {"round_luminaire_round_luminous_opening.ldt", {0.9045, "same table as absolute.ldt"}},
    {"symmetry_about_vertical_axis.ldt", {0.9045, "1000 lm stated, 904.5 lm in the table"}},
    {"symmetry_to_c0c180.ldt", {3.1408, "1000 lm stated, 3140.8 lm in the table"}},
    {"symmetry_to_c0c90c180c270.ldt", {2.0947, "1000 lm stated, 2094.7 lm in the table"}},
    {"symmetry_to_c90c270.ldt", {3.1408, "1000 lm stated, 3140.8 lm in the table"}},
};

TEST(Photometry, EveryFileParsesAndIntegratesAsTheIndependentQuadrature) {
  const auto files = photometryFiles();
  ASSERT_GE(files.size(), 44u);  // the 29 IES and 15 EULUMDAT files of tests/data
  for (const auto& path : files) {
    SCOPED_TRACE(path.filename().string());
    const PhotometricDistribution d = loadPhotometry(path);
    const double reference = referenceLumens(d.data());
    EXPECT_NEAR(d.integratedLumens() / reference, 1.0, 2e-3);
    EXPECT_GT(d.maxIntensity(), 0.0);
    if (!d.data().stated_lumens) continue;
    const double ratio = d.integratedLumens() / *d.data().stated_lumens;
    const auto known = kInconsistentHeaders.find(path.filename().string());
    if (known == kInconsistentHeaders.end()) {
      // Relative IES photometry of a real luminaire: the flux out is the lamps' times an LOR
      // in (0, 1]; the header does not give the LOR, so this is what can be asserted.
      EXPECT_GT(ratio, 0.5);
      EXPECT_LE(ratio, 1.0);
    } else {
      EXPECT_NEAR(ratio, known->second.first, 1e-3) << known->second.second;
    }
  }
}

// Headers that describe their table: a bare isotropic 1000 lm lamp, in each format.
TEST(Photometry, ConsistentHeadersAgreeWithTheIntegral) {
  const double cd = 1000.0 / (4.0 * kPi);
  std::ostringstream ies;
  ies.precision(17);
  ies << "IESNA:LM-63-2002\n[TEST] isotropic\nTILT=NONE\n1 1000 1 5 1 1 2 0 0 0\n1 1 100\n0 45 90 135 180\n0\n";
  for (int i = 0; i < 5; ++i) ies << cd << " ";
  const auto a = parseIes(ies.str(), "iso.ies");
  EXPECT_NEAR(a.integratedLumens() / *a.data().stated_lumens, 1.0, 1e-9);

  std::ostringstream ldt;
  ldt.precision(17);
  ldt << "ACME\n1\n1\n1\n0\n5\n45\nR\nN\nL\nF\nD\n0\n0\n0\n0\n0\n0\n0\n0\n0\n50\n100\n1\n0\n1\n1\nlamp\n1000\n3000\n80\n10\n";
  for (int i = 0; i < 10; ++i) ldt << "0.5\n";
  ldt << "0\n0\n45\n90\n135\n180\n";
  for (int i = 0; i < 5; ++i) ldt << cd << "\n";  // cd per 1000 lm of a 1000 lm lamp
  const auto b = parseEulumdat(ldt.str(), "iso.ldt");
  EXPECT_NEAR(b.integratedLumens() / *b.data().stated_lumens, 1.0, 1e-9);
  EXPECT_NEAR(b.intensity({0.3, 0.4, -0.5}), cd, 1e-9);
}

TEST(Photometry, CosineDistributionIntegratesToPiAndHasA120DegreeBeam) {
  // I = 100 cos γ on 0–90° every degree: Φ = π · 100; half intensity at γ = 60°.
  std::ostringstream ies;
  ies << "IESNA:LM-63-2019\nTILT=NONE\n1 -1 1 91 1 1 2 0 0 0\n1 1.00001 10\n";
  for (int g = 0; g <= 90; ++g) ies << g << " ";
  ies << "\n0\n";
  for (int g = 0; g <= 90; ++g) ies << 100.0 * std::cos(g * kDeg) << " ";
  const auto d = parseIes(ies.str(), "cos.ies");
  EXPECT_NEAR(d.integratedLumens() / (kPi * 100.0), 1.0, 1e-4);
  EXPECT_NEAR(d.beamAngles().plane_0_180, 120.0, 0.05);
  EXPECT_NEAR(d.beamAngles().plane_90_270, 120.0, 0.05);
  EXPECT_NEAR(d.maxAngleFromAxisDeg(), 90.0, 1e-9);
  EXPECT_EQ(d.intensity({0, 0, 1}), 0.0);  // straight up: outside the measured range
  EXPECT_NEAR(d.intensity({std::sin(0.5), 0, -std::cos(0.5)}), 100.0 * std::cos(0.5), 0.01);
  EXPECT_EQ(d.data().format, photometry::FileFormat::lm63_2019);
  EXPECT_DOUBLE_EQ(d.data().multiplier, 1.0);  // 2019's second field is the generation type
}

// Types A and B over −90…90 in both angles cover the front hemisphere: Φ = 2π I.
TEST(Photometry, TypesAAndBCoverTheFrontHemisphere) {
  for (const int type : {2, 3}) {
    std::ostringstream ies;
    ies << "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 7 4 " << type << " 2 0 0 0\n1 1 10\n-90 -60 -30 0 30 60 90\n0 30 60 90\n";
    for (int i = 0; i < 28; ++i) ies << "50 ";
    const auto d = parseIes(ies.str(), "ab.ies");
    EXPECT_EQ(d.data().symmetry, photometry::Symmetry::lateral);
    EXPECT_NEAR(d.integratedLumens() / (2.0 * kPi * 50.0), 1.0, 1e-9) << "type " << type;
    EXPECT_NEAR(d.intensity({0.3, -0.2, -0.9}), 50.0, 1e-9);
    EXPECT_EQ(d.intensity({0.0, 0.1, 1.0}), 0.0);
  }
}

// Type B: a beam that exists only at H = 40° (towards +X in the frame's convention).
TEST(Photometry, TypeBHorizontalAnglesTurnTowardsPlusX) {
  std::ostringstream ies;
  ies << "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3 7 2 2 0 0 0\n1 1 10\n-10 0 10\n-90 -60 -30 0 30 40 90\n";
  for (int h = 0; h < 7; ++h)
    for (int v = 0; v < 3; ++v) ies << (h == 5 && v == 1 ? 1000 : 0) << " ";
  const auto d = parseIes(ies.str(), "b.ies");
  const Vec3 towards(std::sin(40 * kDeg), 0.0, -std::cos(40 * kDeg));
  EXPECT_NEAR(d.intensity(towards), 1000.0, 1e-6);
  EXPECT_EQ(d.intensity({-towards.x, 0.0, towards.z}), 0.0);
}

std::vector<double> numbersOf(std::string_view text) {
  std::vector<double> out;
  std::string token;
  for (const char c : std::string(text) + " ") {
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == ',') {
      if (!token.empty()) out.push_back(std::stod(token));
      token.clear();
    } else {
      token += c;
    }
  }
  return out;
}

// The same file rewritten with every plane written out: the symmetric and the explicit file
// must give the same intensities everywhere.
void expectSameDistribution(const PhotometricDistribution& a, const PhotometricDistribution& b) {
  for (double c = 0.0; c <= 360.0; c += 7.3)
    for (double g = 0.0; g <= 180.0; g += 3.1)
      ASSERT_NEAR(a.intensityAt(c, g), b.intensityAt(c, g), 1e-9 * a.maxIntensity()) << c << "," << g;
  EXPECT_NEAR(a.integratedLumens(), b.integratedLumens(), 1e-9 * a.integratedLumens());
}

// IES quadrant files (planes 0–90): the explicit file lists 0–360 with each plane's value from
// its mirror image in the first quadrant.
TEST(Photometry, IesQuadrantSymmetryExpandsLikeTheExplicitFile) {
  for (const char* name : {"mgf_luminar.ies", "mgf_rs2gn.ies", "mgf_to2c-a01.ies", "mgf_flexxa.ies"}) {
    SCOPED_TRACE(name);
    const std::string text = readText(test::testData() / "photometry/ies" / name);
    const size_t tilt = text.find("TILT=NONE");
    const size_t body = text.find('\n', tilt) + 1;
    const std::vector<double> n = numbersOf(std::string_view(text).substr(body));
    const auto nv = static_cast<size_t>(n[3]), nh = static_cast<size_t>(n[4]);
    const std::vector<double> v(n.begin() + 13, n.begin() + 13 + nv);
    const std::vector<double> h(n.begin() + 13 + nv, n.begin() + 13 + nv + nh);
    ASSERT_DOUBLE_EQ(h.back(), 90.0);
    std::vector<std::pair<double, size_t>> planes;  // full angle, source plane
    for (size_t k = 0; k < nh; ++k)
      for (const double c : {h[k], 180.0 - h[k], 180.0 + h[k], 360.0 - h[k]}) planes.emplace_back(c, k);
    std::sort(planes.begin(), planes.end());
    planes.erase(std::unique(planes.begin(), planes.end(), [](auto& x, auto& y) { return x.first == y.first; }), planes.end());
    std::ostringstream full;
    full << "IESNA:LM-63-2002\nTILT=NONE\n";
    for (size_t k = 0; k < 13; ++k) full << (k == 4 ? static_cast<double>(planes.size()) : n[k]) << " ";
    full << "\n";
    for (const double x : v) full << x << " ";
    full << "\n";
    for (const auto& p : planes) full << p.first << " ";
    full << "\n";
    for (const auto& p : planes) {
      for (size_t k = 0; k < nv; ++k) full << n[13 + nv + nh + p.second * nv + k] << " ";
      full << "\n";
    }
    const auto symmetric = parseIes(text, name);
    const auto explicit_file = parseIes(full.str(), "full.ies");
    EXPECT_EQ(explicit_file.data().symmetry, photometry::Symmetry::none);
    expectSameDistribution(symmetric, explicit_file);
  }
}

// EULUMDAT Isym 1–4: the explicit file (Isym 0) lists every C-plane; the plane a symmetric
// file stores for each is found here from the format's own description.
TEST(Photometry, EulumdatSymmetriesExpandLikeTheExplicitFile) {
  for (const char* name : {"symmetry_about_vertical_axis.ldt", "symmetry_to_c0c180.ldt", "symmetry_to_c90c270.ldt",
                           "symmetry_to_c0c90c180c270.ldt"}) {
    SCOPED_TRACE(name);
    std::vector<std::string> lines;
    {
      std::istringstream in(readText(test::testData() / "photometry/ldt" / name));
      for (std::string l; std::getline(in, l);) lines.push_back(l);
    }
    const int isym = std::stoi(lines[2]), mc = std::stoi(lines[3]), ng = std::stoi(lines[5]);
    const int sets = std::stoi(lines[25]);
    const size_t c_first = 26 + 6 * sets + 10, g_first = c_first + mc, i_first = g_first + ng;
    std::vector<double> c(mc);
    for (int k = 0; k < mc; ++k) c[k] = std::stod(lines[c_first + k]);
    // Index of the stored plane (in storage order) that carries full plane k.
    auto stored = [&](int k) -> int {
      const double a = c[k];
      switch (isym) {
        case 1: return 0;
        case 2: return a <= 180.0 ? k : mc - k;
        case 3: {  // stored C270 … C90: position p holds plane (3mc/4 + p) mod mc
          const double folded = (a > 90.0 && a < 270.0) ? std::fmod(540.0 - a, 360.0) : a;
          const int plane = static_cast<int>(std::lround(folded / (360.0 / mc))) % mc;
          return (plane - 3 * mc / 4 + mc) % mc;
        }
        case 4: {
          double f = std::fmod(a, 180.0);
          if (f > 90.0) f = 180.0 - f;
          return static_cast<int>(std::lround(f / (360.0 / mc)));
        }
      }
      return k;
    };
    std::ostringstream full;
    for (size_t i = 0; i < c_first + mc + ng; ++i) full << (i == 2 ? "0" : lines[i]) << "\n";
    for (int k = 0; k < mc; ++k)
      for (int g = 0; g < ng; ++g) full << lines[i_first + static_cast<size_t>(stored(k)) * ng + g] << "\n";
    const auto symmetric = loadPhotometry(test::testData() / "photometry/ldt" / name);
    const auto explicit_file = parseEulumdat(full.str(), "full.ldt");
    EXPECT_EQ(explicit_file.data().symmetry, photometry::Symmetry::none);
    expectSameDistribution(symmetric, explicit_file);
  }
}

// The shared C90–C270 file (Isym 3, data stored C270 … C0 … C90) holds the same luminaire as
// the C0–C180 file (Isym 2) turned by 90°: I₃(C, γ) = I₂(C + 90°, γ) everywhere. Reading Isym 3
// in any other plane order breaks the identity, so it checks the storage order against the
// files' own writer.
TEST(Photometry, EulumdatC90C270FileIsTheC0C180FileTurned) {
  const auto c0 = loadPhotometry(test::testData() / "photometry/ldt/symmetry_to_c0c180.ldt");
  const auto c90 = loadPhotometry(test::testData() / "photometry/ldt/symmetry_to_c90c270.ldt");
  for (double c = 0.0; c < 360.0; c += 5.0)
    for (double g = 0.0; g <= 90.0; g += 2.5) ASSERT_NEAR(c90.intensityAt(c, g), c0.intensityAt(c + 90.0, g), 1e-9) << c << "," << g;
  EXPECT_GT(std::abs(c90.intensityAt(10.0, 30.0) - c0.intensityAt(10.0, 30.0)), 1.0);  // not trivially equal
}

TEST(Photometry, NumbersWrapAnyWayAndCommasSeparate) {
  const fs::path path = test::testData() / "photometry/ies/mgf_luminar.ies";
  const std::string text = readText(path);
  const size_t body = text.find('\n', text.find("TILT=NONE")) + 1;
  std::string wrapped = text.substr(0, body);
  const auto numbers = numbersOf(std::string_view(text).substr(body));
  for (size_t i = 0; i < numbers.size(); ++i) {
    std::ostringstream x;
    x << numbers[i];
    wrapped += x.str() + (i % 3 == 0 ? ",\r\n" : i % 3 == 1 ? " , " : "\t");
  }
  expectSameDistribution(parseIes(text, path), parseIes(wrapped, "wrapped.ies"));
}

TEST(Photometry, MultipliersUnitsAndAbsolutePhotometry) {
  const fs::path dir = test::testData() / "photometry/ies";
  const auto plain = loadPhotometry(dir / "lm63-1995_absolute_photometry.ies");
  const auto times = loadPhotometry(dir / "lm63-1995_absolute_photometry_with_multiplier.ies");
  EXPECT_TRUE(plain.data().absolute);
  EXPECT_FALSE(plain.data().stated_lumens.has_value());
  EXPECT_NEAR(times.maxIntensity(), 1.5 * 2200.0, 1e-9);
  EXPECT_NEAR(times.integratedLumens(), 1.5 * plain.integratedLumens(), 1e-9);
  // 0.12 0.34 0.56 in feet and in metres.
  EXPECT_NEAR(loadPhotometry(dir / "lm63-1995_imperial_units.ies").data().size_m.y, 0.34 * 0.3048, 1e-12);
  EXPECT_NEAR(loadPhotometry(dir / "lm63-1995_metric_units.ies").data().size_m.y, 0.34, 1e-12);
  // 1986 files: ballast factor × ballast-lamp factor; k87023 has 0.95 × 1.
  const auto k = loadPhotometry(dir / "mgf_k87023.ies");
  EXPECT_EQ(k.data().format, photometry::FileFormat::lm63_1986);
  EXPECT_NEAR(k.maxIntensity(), 0.95 * 2605.0, 1e-9);
  const auto old = parseIes("label\nTILT=NONE\n1 1000 2 2 1 1 2 0 0 0 0.5 0.8 10\n0 90\n0\n100 100\n", "old.ies");
  EXPECT_NEAR(old.maxIntensity(), 100.0 * 2 * 0.5 * 0.8, 1e-9);
  const auto iesna91 = parseIes("IESNA91\n[TEST] x\nTILT=NONE\n1 1000 2 2 1 1 2 0 0 0 0.5 0.8 10\n0 90\n0\n100 100\n", "91.ies");
  EXPECT_EQ(iesna91.data().format, photometry::FileFormat::lm63_1991);
  const auto tilted = parseIes("TILTED FLOODLIGHT\nTILT = NONE\n1 1000 1 2 1 1 2 0 0 0 1 1 10\n0 90\n0\n7 7\n", "tilted.ies");
  EXPECT_EQ(tilted.data().header.front().second, "TILTED FLOODLIGHT");
  EXPECT_NEAR(iesna91.maxIntensity(), 100.0 * 2 * 0.5 * 0.8, 1e-9);
  const auto newer = parseIes("IESNA:LM-63-2002\nTILT=NONE\n1 1000 2 2 1 1 2 0 0 0 0.5 0.8 10\n0 90\n0\n100 100\n", "new.ies");
  EXPECT_NEAR(newer.maxIntensity(), 100.0 * 2 * 0.5, 1e-9);
  // EULUMDAT: lamp sets add up (500 + 1200 + 500 lm).
  EXPECT_NEAR(loadPhotometry(test::testData() / "photometry/ldt/multiple_lamp_sets.ldt").data().lamp_lumens, 2200.0, 1e-9);
  // Keywords and [MORE].
  const auto relative = loadPhotometry(dir / "lm63-1995_relative_photometry.ies");
  const auto& header = relative.data().header;
  const auto more = std::find_if(header.begin(), header.end(), [](auto& kv) { return kv.first == "LUMINAIRE"; });
  ASSERT_NE(more, header.end());
  EXPECT_NE(more->second.find("Licensed under MIT License"), std::string::npos);
}

TEST(Photometry, TiltIncludedAndFromAFileBesideTheIesFile) {
  const std::string body = "1 1000 1 2 1 1 2 0 0 0 1 1 10\n0 90\n0\n100 100\n";
  const auto inc = parseIes("IESNA:LM-63-2002\nTILT=INCLUDE\n1\n3\n0 45 90\n1 0.8 0.5\n" + body, "tilt.ies");
  ASSERT_TRUE(inc.data().tilt.has_value());
  EXPECT_NEAR(inc.data().tilt->factorAt(67.5), 0.65, 1e-12);
  EXPECT_NEAR(inc.maxIntensity(), 100.0, 1e-12);

  const fs::path dir = test::freshTempDir("photometry_tilt");
  fs::create_directories(dir / "sub");
  std::ofstream(dir / "sub" / "lamp.tlt") << "2\n2\n0 90\n1 0.5\n";
  std::ofstream(dir / "outside.tlt") << "2\n2\n0 90\n1 0.5\n";
  const std::string ies = "IESNA:LM-63-2002\nTILT=lamp.tlt\n" + body;
  const auto from_file = parseIes(ies, dir / "sub" / "a.ies");
  ASSERT_TRUE(from_file.data().tilt.has_value());
  EXPECT_EQ(from_file.data().tilt->lamp_geometry, 2);
  EXPECT_NEAR(from_file.data().tilt->factorAt(45.0), 0.75, 1e-12);
  for (const std::string bad : {"../outside.tlt", "/etc/passwd", "missing.tlt"}) {
    try {
      parseIes("IESNA:LM-63-2002\nTILT=" + bad + "\n" + body, dir / "sub" / "a.ies");
      ADD_FAILURE() << bad << " was read";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("a.ies:2: TILT"), std::string::npos) << e.what();
    }
  }
}

void expectInputError(const std::function<void()>& parse, const std::string& file, const std::string& part) {
  try {
    parse();
    ADD_FAILURE() << "accepted: " << part;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file), std::string::npos) << what;
    EXPECT_NE(what.find(part), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(Photometry, BadIesFilesGiveOneLineErrors) {
  auto ies = [](std::string text) { return [text] { parseIes(text, "bad.ies"); }; };
  const std::string head = "IESNA:LM-63-2002\nTILT=NONE\n";
  expectInputError(ies(""), "bad.ies", "no TILT= line");
  expectInputError(ies(head), "bad.ies", "number of lamps: the file ends before it");
  expectInputError(ies(head + "1 1000 1 999999999 1 1 2 0 0 0 1 1 0\n"), "bad.ies:3", "number of vertical angles");
  expectInputError(ies(head + "1 1000 1 -3 1 1 2 0 0 0 1 1 0\n"), "bad.ies:3", "number of vertical angles");
  // 50000 × 50000 values declared, four given: refused before anything is allocated.
  expectInputError(ies(head + "1 1000 1 50000 50000 1 2 0 0 0 1 1 0\n0 1 2 3\n"), "bad.ies", "more than 10 million values");
  expectInputError(ies(head + "1 1000 1 5000 1000 1 2 0 0 0 1 1 0\n0 1 2 3\n"), "bad.ies", "needs 5006000 numbers");
  expectInputError(ies(head + "1 1000 1 2 1 1 2 0 0 0 1 1 0\n0 90\n0\n100 nan\n"), "bad.ies:6", "candela value 2");
  expectInputError(ies(head + "1 1000 1 2 1 1 2 0 0 0 1 1 0\n0 90\n0\n100 1e999\n"), "bad.ies:6", "expected a finite number");
  expectInputError(ies(head + "1 1000 1 2 1 1 2 0 0 0 1 1 0\n0 90\n0\n100 -1\n"), "bad.ies:6", "is negative");
  expectInputError(ies(head + "1 1000 1e200 2 1 1 2 0 0 0 1 1 0\n0 90\n0\n1e200 1\n"), "bad.ies:6", "exceeds 1e12 cd");
  expectInputError(ies(head + "1 1000 1 2 1 1 2 0 0 0 1 1 0\n90 0\n0\n100 1\n"), "bad.ies:4", "angles must increase");
  expectInputError(ies(head + "1 1000 1 2 2 1 2 0 0 0 1 1 0\n0 90\n0 45\n1 1 1 1\n"), "bad.ies", "none of LM-63's");
  expectInputError(ies(head + "1 1000 0 2 1 1 2 0 0 0 1 1 0\n0 90\n0\n1 1\n"), "bad.ies", "candela multiplier");
  expectInputError(ies(head + "1 1000 1 2 1 4 2 0 0 0 1 1 0\n0 90\n0\n1 1\n"), "bad.ies:3", "photometric type");
  expectInputError(ies("TILT=INCLUDE\n1 99999999\n"), "bad.ies", "TILT number of angles");
}

TEST(Photometry, BadEulumdatFilesGiveOneLineErrors) {
  const std::string good = readText(test::testData() / "photometry/ldt/symmetry_to_c90c270.ldt");
  auto ldt = [](std::string text) { return [text] { parseEulumdat(text, "bad.ldt"); }; };
  auto replaceLine = [&](int line, const std::string& value) {
    std::istringstream in(good);
    std::string out;
    int k = 1;
    for (std::string l; std::getline(in, l); ++k) out += (k == line ? value : l) + "\n";
    return out;
  };
  expectInputError(ldt(""), "bad.ldt", "Ityp");
  expectInputError(ldt(replaceLine(4, "1000000000")), "bad.ldt:4", "Mc");
  expectInputError(ldt(replaceLine(6, "-37")), "bad.ldt:6", "Ng");
  expectInputError(ldt(replaceLine(4, "38")), "bad.ldt", "cannot carry symmetry indicator 3");
  expectInputError(ldt(replaceLine(3, "7")), "bad.ldt:3", "Isym");
  expectInputError(ldt(replaceLine(26, "999")), "bad.ldt:26", "number of lamp sets");
  expectInputError(ldt(replaceLine(29, "0")), "bad.ldt", "lamp flux");
  expectInputError(ldt(good.substr(0, good.size() / 2)), "bad.ldt", "needs");
  expectInputError(ldt(replaceLine(120, "-5")), "bad.ldt:120", "is negative");
}

// Every prefix of every real file, and files of random bytes: a parse either succeeds or ends
// in an InputError; nothing else escapes and nothing hangs.
TEST(Photometry, TruncatedAndRandomBytesNeverEscapeAsAnythingButInputError) {
  std::mt19937 random(7);
  for (const auto& path : photometryFiles()) {
    const std::string text = readText(path);
    for (size_t cut = 0; cut < text.size(); cut += 23) {
      try {
        photometry::parsePhotometry(std::string_view(text).substr(0, cut), path);
      } catch (const InputError&) {
      }
    }
    for (int k = 0; k < 20; ++k) {
      std::string noisy = text;
      for (int j = 0; j < 8; ++j) noisy[random() % noisy.size()] = static_cast<char>(random() % 256);
      try {
        // Noise in the header must still come out as UTF-8 (it reaches JSON).
        const PhotometricDistribution d = photometry::parsePhotometry(noisy, path);
        for (const auto& [key, value] : d.data().header)
          EXPECT_TRUE(photometry::isValidUtf8(key) && photometry::isValidUtf8(value)) << path << ": " << key;
      } catch (const InputError&) {
      }
    }
  }
  SUCCEED();
}

}  // namespace
}  // namespace rad
