// Spectra against independent references: the CSV reader's refusals, the built-in CIE table
// against the CSV it came from, projections against trapezoid integrals computed here, and the
// representation the plan picks.
#include "engine/spectral/cie_cmf.h"
#include "engine/spectral/spectral_basis.h"
#include "engine/plan/spectral_plan.h"
#include "engine/spectral/spectrum_csv.h"
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/spectral_reference.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>

namespace rad::spectral {
namespace {

using test::ReferenceTable;
using test::readReferenceTable;

std::filesystem::path spectrumFile(const std::string& name) { return rad::test::testData() / "spectra" / name; }

// The message of the InputError that parsing `text` throws ("" when it parses).
std::string parseError(const std::string& text) {
  try {
    parseSpectrumCsv(text, "s.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SpectrumCsv, ReadsCommentsHeaderAndRows) {
  const SpectrumTable t = parseSpectrumCsv("\xEF\xBB\xBF# a lamp\r\nwavelength_nm, power\r\n\r\n400, 1\r\n# mid\n500,2.5\n600,0\n", "s.csv");
  ASSERT_EQ(t.columns, std::vector<std::string>{"power"});
  EXPECT_EQ(t.wavelengths_nm, (std::vector<double>{400, 500, 600}));
  EXPECT_EQ(t.values[0], (std::vector<double>{1, 2.5, 0}));
  const SampledSpectrum s = t.spectrum("", Outside::zero);
  EXPECT_DOUBLE_EQ(s(450), 1.75);
  EXPECT_DOUBLE_EQ(s(399), 0.0);
  EXPECT_DOUBLE_EQ(t.spectrum("power", Outside::hold)(700), 0.0);
}

TEST(SpectrumCsv, WithoutHeaderTheColumnIsValue) {
  const SpectrumTable t = parseSpectrumCsv("380,0.5\n780,0.5", "s.csv");
  EXPECT_EQ(t.columns, std::vector<std::string>{"value"});
}

TEST(SpectrumCsv, RefusalsNameFileLineAndProblem) {
  EXPECT_EQ(parseError("wavelength_nm,v\n400,1\n400,2\n"),
            "s.csv:3: wavelength '400' does not increase (the row before has 400 nm): wavelengths must strictly increase");
  EXPECT_EQ(parseError("400,1\n390,2\n").substr(0, 9), "s.csv:2: ");
  EXPECT_EQ(parseError("wavelength_nm,v\n400,nan\n500,1\n"), "s.csv:2: 'v': 'nan' is not finite");
  EXPECT_EQ(parseError("400,1\n500,inf\n"), "s.csv:2: 'value': 'inf' is not finite");
  EXPECT_EQ(parseError("400,1\n500,-0.1\n"), "s.csv:2: 'value': '-0.1' is negative (power and reflectance are not)");
  EXPECT_EQ(parseError("# only a comment\nwavelength_nm,v\n"), "s.csv: no data rows (expected wavelength_nm,value lines)");
  EXPECT_EQ(parseError(""), "s.csv: no data rows (expected wavelength_nm,value lines)");
  EXPECT_EQ(parseError("400,1\n"), "s.csv: only one data row: a spectrum needs at least two wavelengths");
  EXPECT_EQ(parseError("400,1\n500,1,2\n"), "s.csv:2: expected 2 fields, got 3");
  EXPECT_EQ(parseError("400,1\n500,\n"), "s.csv:2: 'value': empty field");
  EXPECT_EQ(parseError("400,1\n5x0,1\n"), "s.csv:2: wavelength: '5x0' is not a number");
  EXPECT_EQ(parseError("400,1\nwavelength,v\n"), "s.csv:2: wavelength: 'wavelength' is not a number");
  EXPECT_EQ(parseError("-400,1\n500,1\n"), "s.csv:1: wavelength '-400' must be positive");
  EXPECT_EQ(parseError("just one field\n"), "s.csv:1: the header needs a wavelength column and at least one value column");
}

TEST(SpectrumCsv, ASeveralColumnFileNeedsAColumn) {
  const SpectrumTable t = readSpectrumCsv(spectrumFile("cornell_box_reflectance.csv"));
  try {
    t.spectrum("", Outside::hold);
    FAIL() << "no column named";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("3 value columns (white, green, red): name one as FILE.csv#COLUMN"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(t.spectrum("blue", Outside::hold), InputError);
  EXPECT_DOUBLE_EQ(t.spectrum("red", Outside::hold)(400), 0.04);
}

TEST(SpectrumCsv, MissingFileIsAnInputError) {
  EXPECT_THROW(readSpectrumCsv("/nonexistent/lamp.csv"), InputError);
  try {
    readSpectrumCsv(rad::test::testData() / "spectra");
    FAIL() << "a folder read as a spectrum";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(": is a folder, expected a spectrum file (.csv)"), std::string::npos) << e.what();
  }
}

// Random bytes and mutated real files: parsing either succeeds or throws InputError, never
// anything else, and a spectrum it accepts is finite everywhere.
TEST(SpectrumCsv, GarbageGivesInputErrorOnly) {
  std::mt19937 rng(1234);
  const std::string alphabet = "0123456789.,-+eE#\n\r \tnaif\xEF\xBB\xBF";
  std::ifstream in(spectrumFile("lamp_mercury.csv"));
  const std::string real((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (int i = 0; i < 3000; ++i) {
    std::string text = i % 2 ? real : std::string();
    const size_t edits = 1 + rng() % 40;
    for (size_t k = 0; k < edits; ++k) {
      const char c = alphabet[rng() % alphabet.size()];
      if (text.empty() || rng() % 3 == 0) text.insert(text.begin() + (text.empty() ? 0 : rng() % text.size()), c);
      else text[rng() % text.size()] = c;
    }
    try {
      const SpectrumTable t = parseSpectrumCsv(text, "fuzz.csv");
      for (const auto& column : t.values)
        for (double v : column) ASSERT_TRUE(std::isfinite(v) && v >= 0.0);
    } catch (const InputError& e) {
      ASSERT_EQ(std::string(e.what()).find('\n'), std::string::npos);
      ASSERT_EQ(std::string(e.what()).rfind("fuzz.csv", 0), 0u);
    }
  }
}

TEST(Cie1931, BuiltInTableIsTheCsv) {
  const ReferenceTable csv = readReferenceTable(spectrumFile("cie_1931_2deg_cmf.csv"));
  const auto table = cie1931Cmf();
  ASSERT_EQ(table.size(), csv.rows.size());
  for (size_t i = 0; i < table.size(); ++i) {
    ASSERT_EQ(table[i].nm, csv.rows[i][0]);
    ASSERT_EQ(table[i].x, csv.rows[i][1]);
    ASSERT_EQ(table[i].y, csv.rows[i][2]);
    ASSERT_EQ(table[i].z, csv.rows[i][3]);
  }
}

TEST(Cie1931, IntegralsAndRec709) {
  // Σ ȳ at 1 nm over 360–830 is 106.857 (CIE 15:2004 normalisation constant); the
  // piecewise-linear integral removes half of the two end samples, both below 4e-6.
  EXPECT_NEAR(integrate(cmfY(), kCmfMinNm, kCmfMaxNm), 106.8569, 1e-3);
  // BT.709: the D65 white (0.3127, 0.3290) is (1, 1, 1); Y of a colour is its luminance().
  const Vec3 d65(0.3127 / 0.3290, 1.0, (1.0 - 0.3127 - 0.3290) / 0.3290);
  const Rgb white = xyzToRec709(d65);
  EXPECT_NEAR(white.r, 1.0, 1e-12);
  EXPECT_NEAR(white.g, 1.0, 1e-12);
  EXPECT_NEAR(white.b, 1.0, 1e-12);
  for (const Rgb& c : {Rgb(1, 0, 0), Rgb(0, 1, 0), Rgb(0, 0, 1), Rgb(0.3, 0.5, 0.9)})
    EXPECT_NEAR(rec709ToXyz(c).y, luminance(c), 1e-4);
  // The sRGB standard's XYZ → RGB matrix (IEC 61966-2-1), first row.
  const Rgb x = xyzToRec709(Vec3(1, 0, 0));
  EXPECT_NEAR(x.r, 3.2404542, 2e-3);
  EXPECT_NEAR(x.g, -0.9692660, 2e-3);
  EXPECT_NEAR(x.b, 0.0556434, 2e-3);
}

std::vector<SpectralBasis> allBases() {
  return {SpectralBasis::rgb(), SpectralBasis::fourSample(), SpectralBasis::bands(81)};
}

TEST(SpectralBasis, ConstantSpectrumRoundTrips) {
  const SampledSpectrum c = SampledSpectrum::constant(0.7);
  const double white_y = test::trapezoidCmf(rad::test::testData(), [](double) { return 1.0; })[1];
  for (const auto& basis : allBases()) {
    const Coefficients refl = basis.project(c, Quantity::reflectance);
    for (double v : refl) EXPECT_NEAR(v, 0.7, 1e-9) << basis.name();
    const Coefficients back = basis.project(basis.reconstruct(refl, Quantity::reflectance), Quantity::reflectance);
    for (size_t k = 0; k < back.size(); ++k) EXPECT_NEAR(back[k], refl[k], 1e-9) << basis.name();
    // Equal-energy light of 0.7: its luminance is 0.7 ∫ȳ.
    EXPECT_NEAR(basis.toXyz(basis.project(c, Quantity::emission)).y / (0.7 * white_y), 1.0, 1e-5) << basis.name();
  }
}

TEST(SpectralBasis, LuminanceOfIlluminantsAgainstTrapezoid) {
  for (const char* file : {"cie_illuminant_D65.csv", "cie_illuminant_A.csv", "lamp_incandescent.csv"}) {
    const ReferenceTable ref = readReferenceTable(spectrumFile(file));
    const Vec3 truth = test::trapezoidCmf(rad::test::testData(), [&](double nm) { return ref.at(nm, 1, false); });
    const SampledSpectrum s = readSpectrumCsv(spectrumFile(file)).spectrum("", Outside::zero);
    EXPECT_NEAR(spectrumToXyz(s).y / truth.y, 1.0, 1e-4) << file;
    EXPECT_NEAR(SpectralBasis::rgb().toXyz(SpectralBasis::rgb().project(s, Quantity::emission)).y / truth.y, 1.0, 1e-4) << file;
    const SpectralBasis bands = SpectralBasis::bands(81);
    EXPECT_NEAR(bands.toXyz(bands.project(s, Quantity::emission)).y / truth.y, 1.0, 1e-3) << file;
    const SpectralBasis four = SpectralBasis::fourSample();
    EXPECT_NEAR(four.toXyz(four.project(s, Quantity::emission)).y / truth.y, 1.0, 0.005) << file;
  }
}

TEST(SpectralBasis, SodiumLineIsInvisibleToFourSamples) {
  const SampledSpectrum lps = readSpectrumCsv(spectrumFile("lamp_low_pressure_sodium.csv")).spectrum("", Outside::zero);
  EXPECT_NEAR(projectionError(SpectralBasis::fourSample(), lps, Quantity::emission).luminance, -1.0, 1e-9);
  EXPECT_LT(std::abs(projectionError(SpectralBasis::bands(81), lps, Quantity::emission).luminance), 0.01);
  // Its colour: the 589 nm line lies on the spectral locus at x ≈ 0.575, y ≈ 0.424.
  const Vec3 xyz = spectrumToXyz(lps);
  EXPECT_NEAR(xyz.x / (xyz.x + xyz.y + xyz.z), 0.575, 0.01);
  EXPECT_NEAR(xyz.y / (xyz.x + xyz.y + xyz.z), 0.424, 0.01);
}

TEST(SpectralBasis, ArithmeticAndConversion) {
  EXPECT_EQ(add({1, 2}, {3, 4}), (Coefficients{4, 6}));
  EXPECT_EQ(multiply({1, 2}, {3, 4}), (Coefficients{3, 8}));
  EXPECT_EQ(scaled({1, 2}, 0.5), (Coefficients{0.5, 1}));
  EXPECT_THROW(add({1}, {1, 2}), std::invalid_argument);
  const SpectralBasis four = SpectralBasis::fourSample(), bands = SpectralBasis::bands(81), rgb = SpectralBasis::rgb();
  for (double v : convert(four, {0.4, 0.4, 0.4, 0.4}, bands, Quantity::reflectance)) EXPECT_NEAR(v, 0.4, 1e-12);
  for (double v : convert(bands, Coefficients(81, 0.3), rgb, Quantity::reflectance)) EXPECT_NEAR(v, 0.3, 1e-9);
  // A colour rebuilt from RGB projects back onto itself while no box weight is cut.
  const Coefficients orange{0.8, 0.4, 0.1};
  const Coefficients back = convert(rgb, orange, bands, Quantity::emission);
  const Rgb again = bands.toRec709(back);
  EXPECT_NEAR(again.r, 0.8, 1e-3);
  EXPECT_NEAR(again.g, 0.4, 1e-3);
  EXPECT_NEAR(again.b, 0.1, 1e-3);
}

TEST(SpectralBasis, ReflectionError) {
  const SampledSpectrum grey = SampledSpectrum::constant(0.5);
  const auto lamp = [](const char* f) { return readSpectrumCsv(spectrumFile(f)).spectrum("", Outside::zero); };
  const SampledSpectrum orange = readSpectrumCsv(spectrumFile("colorchecker_reflectance.csv")).spectrum("orange", Outside::hold);
  for (const auto& basis : allBases())
    EXPECT_NEAR(reflectionError(basis, grey, lamp("lamp_incandescent.csv")), 0.0, 1e-9) << basis.name();
  EXPECT_EQ(reflectionError(SpectralBasis::fourSample(), orange, lamp("lamp_low_pressure_sodium.csv")), -1.0);
  EXPECT_LT(std::abs(reflectionError(SpectralBasis::bands(81), orange, lamp("lamp_low_pressure_sodium.csv"))), 0.01);
  EXPECT_LT(std::abs(reflectionError(SpectralBasis::bands(81), orange, lamp("lamp_incandescent.csv"))), 0.005);
}

// ---- the plan -------------------------------------------------------------------------------

Scene roomWithLamp() {
  Scene scene;
  const uint32_t m = rad::test::addMaterial(scene, 0.5);
  scene.materials[m].name = "wall";
  rad::test::addClosedBox(scene, {0, 0, 0}, {1, 1, 1}, m);
  PunctualLight l = rad::test::pointLight({0.5, 0.5, 0.5}, 100.0);
  l.name = "lamp";
  scene.lights.push_back(l);
  return scene;
}

SpectrumAssignment assign(SpectrumAssignment::Target t, std::string name, const std::string& file, std::string column = "") {
  return {t, std::move(name), spectrumFile(file), std::move(column)};
}

TEST(SpectralPlan, RgbWithoutSpectra) {
  const SpectralPlan plan = planSpectra(roomWithLamp(), BakeOptions{});
  EXPECT_EQ(plan.basis.representation(), Representation::rgb);
  EXPECT_NE(plan.reason.find("no input spectrum"), std::string::npos);
}

TEST(SpectralPlan, SodiumNeedsBandsAndSaysWhy) {
  BakeOptions o;
  o.spectra = {assign(SpectrumAssignment::Target::light, "lamp", "lamp_low_pressure_sodium.csv")};
  const SpectralPlan plan = planSpectra(roomWithLamp(), o);
  EXPECT_EQ(plan.basis.representation(), Representation::bands);
  EXPECT_EQ(plan.basis.channels(), 81u);
  EXPECT_EQ(plan.reason.rfind("bands: lamp_low_pressure_sodium.csv (light:lamp) loses 100% of its luminance in four_sample (threshold 2%)", 0), 0u)
      << plan.reason;
}

TEST(SpectralPlan, ASaturatedReflectanceUnderASmoothLampNeedsBands) {
  // ColorChecker red under CIE A: the reflectance rises steeply between the 557.7 and 631.4 nm
  // samples, where A is strong. The four-sample reflection, worked out here from Meyer's nodes
  // and hat weights ∫ hat_k ȳ, against the trapezoid integral of ρ·A·ȳ:
  const double nodes[] = {456.4, 490.9, 557.7, 631.4};
  const auto hat = [&](int k, double nm) {
    if (nm <= nodes[k]) return k == 0 ? 1.0 : std::max(0.0, (nm - nodes[k - 1]) / (nodes[k] - nodes[k - 1]));
    return k == 3 ? 1.0 : std::max(0.0, (nodes[k + 1] - nm) / (nodes[k + 1] - nodes[k]));
  };
  const ReferenceTable a = readReferenceTable(spectrumFile("cie_illuminant_A.csv"));
  const ReferenceTable cc = readReferenceTable(spectrumFile("colorchecker_reflectance.csv"));
  const size_t red_column = cc.column("red");
  double carried = 0.0, light = 0.0;
  for (int k = 0; k < 4; ++k) {
    const double w = test::trapezoidCmf(rad::test::testData(), [&](double nm) { return hat(k, nm); }).y;
    carried += cc.at(nodes[k], red_column, true) * a.at(nodes[k], 1, false) * w;
    light += a.at(nodes[k], 1, false) * w;
  }
  const double truth = test::trapezoidCmf(rad::test::testData(), [&](double nm) { return cc.at(nm, red_column, true) * a.at(nm, 1, false); }).y /
                       test::trapezoidCmf(rad::test::testData(), [&](double nm) { return a.at(nm, 1, false); }).y;
  const double expected_error = carried / light - truth;
  ASSERT_GT(std::abs(expected_error), kFourSampleThreshold);

  BakeOptions o;
  o.spectra = {assign(SpectrumAssignment::Target::light, "lamp", "cie_illuminant_A.csv"),
               assign(SpectrumAssignment::Target::material, "wall", "colorchecker_reflectance.csv", "red")};
  const SpectralPlan plan = planSpectra(roomWithLamp(), o);
  const InputSpectrum& red = plan.inputs[1];
  EXPECT_NEAR(red.four_sample_reflected, expected_error, 1e-3);
  EXPECT_EQ(red.reflected_light, "cie_illuminant_A.csv (light:lamp)");
  EXPECT_EQ(plan.basis.representation(), Representation::bands) << plan.reason;
  EXPECT_NE(plan.reason.find("reflecting cie_illuminant_A.csv (light:lamp)"), std::string::npos) << plan.reason;
}

TEST(SpectralPlan, SmoothSpectraRunFourSamples) {
  BakeOptions o;
  o.spectra = {assign(SpectrumAssignment::Target::light, "lamp", "lamp_incandescent.csv"),
               assign(SpectrumAssignment::Target::material, "wall", "colorchecker_reflectance.csv", "neutral 8 (.23 D)")};
  const SpectralPlan plan = planSpectra(roomWithLamp(), o);
  EXPECT_EQ(plan.basis.representation(), Representation::four_sample) << plan.reason;
}

TEST(SpectralPlan, LightKeepsItsCandelaAndTakesTheSpectrumsColour) {
  Scene scene = roomWithLamp();
  BakeOptions o;
  o.spectra = {assign(SpectrumAssignment::Target::light, "lamp", "cie_illuminant_A.csv")};
  const SpectralPlan plan = planSpectra(scene, o);
  applyRgbProjections(scene, plan);
  EXPECT_NEAR(luminance(scene.lights[0].intensity), 100.0, 1e-9);
  // Illuminant A is reddish: in Rec.709, R > G > B (CIE A: x = 0.4476, y = 0.4074).
  const Rgb c = scene.lights[0].intensity;
  EXPECT_GT(c.r, c.g);
  EXPECT_GT(c.g, c.b);
  const Vec3 xyz = rec709ToXyz(c);
  EXPECT_NEAR(xyz.x / (xyz.x + xyz.y + xyz.z), 0.4476, 2e-3);
  EXPECT_NEAR(xyz.y / (xyz.x + xyz.y + xyz.z), 0.4074, 2e-3);
  for (const auto& basis : allBases()) {
    SpectralPlan forced = plan;
    forced.basis = basis;
    EXPECT_NEAR(luminance(basis.toRec709(spectralScene(scene, forced).lights[0])), 100.0, 1e-9) << basis.name();
  }
}

TEST(SpectralPlan, UnknownNamesListTheValidOnes) {
  BakeOptions o;
  o.spectra = {assign(SpectrumAssignment::Target::material, "floor", "lamp_incandescent.csv")};
  try {
    planSpectra(roomWithLamp(), o);
    FAIL() << "unknown material accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "spectrum material:floor: the scene has no material named 'floor' (there are: wall)");
  }
  o.spectra = {assign(SpectrumAssignment::Target::light, "sun", "lamp_incandescent.csv")};
  EXPECT_THROW(planSpectra(roomWithLamp(), o), InputError);
}

TEST(SpectralPlan, ReflectanceAboveOneAndDarkLightsAreRefused) {
  const auto dir = rad::test::freshTempDir("spectral_plan");
  std::ofstream(dir / "bright.csv") << "400,0.5\n500,1.5\n";
  std::ofstream(dir / "uv.csv") << "300,1\n350,1\n";
  BakeOptions o;
  o.spectra = {{SpectrumAssignment::Target::material, "wall", dir / "bright.csv", ""}};
  try {
    planSpectra(roomWithLamp(), o);
    FAIL() << "reflectance above 1 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "bright.csv").string() + ":2: reflectance 1.5 at 500 nm is above 1 (spectrum material:wall)");
  }
  o.spectra = {{SpectrumAssignment::Target::light, "lamp", dir / "uv.csv", ""}};
  EXPECT_THROW(planSpectra(roomWithLamp(), o), InputError);
  // Four samples cannot carry a sodium lamp at all: asking for them is an input error.
  o.spectra = {assign(SpectrumAssignment::Target::light, "lamp", "lamp_low_pressure_sodium.csv")};
  o.spectral = SpectralChoice::four_sample;
  Scene scene = roomWithLamp();
  const SpectralPlan plan = planSpectra(scene, o);
  EXPECT_THROW(spectralScene(scene, plan), InputError);
}

}  // namespace
}  // namespace rad::spectral
