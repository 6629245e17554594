// The spectral enclosure identity. A closed room whose surfaces all have reflectance R(λ), lit
// by a source of luminous flux Φ with relative spectrum S(λ), has mean surface illuminance
//
//     E = (Φ / S_T) · ∫ S ȳ / (1 − R) dλ / ∫ S ȳ dλ,
//
// every wavelength reflecting geometrically (1 + R + R² + ...) on its own. The reference is
// integrated here by the trapezoid rule from the CSV files, read without the product's code.
// The bake's own choice (the plan) must meet it within 2%; the test prints how far the RGB
// and four-sample representations are off.
#include "engine/scene/polygon.h"
#include "engine/solver/shooting_solver.h"
#include "engine/spectral/channel_solve.h"
#include "engine/plan/spectral_plan.h"
#include "engine/visibility/embree_scene.h"
#include "storage/memory_store.h"
#include "tests/engine/scene_fixtures.h"
#include "tests/engine/spectral_reference.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <iostream>
#include <numbers>
#include <optional>

namespace rad::spectral {
namespace {

constexpr double kFlux = 1000.0;  // lm
const Vec3 kRoom{4.0, 3.0, 5.0};
constexpr const char* kPatch = "orange";  // ColorChecker patch 7: steep around the sodium line

std::filesystem::path spectrumFile(const std::string& name) { return rad::test::testData() / "spectra" / name; }

double referenceMeanLux(const std::string& lamp_file) {
  const test::ReferenceTable lamp = test::readReferenceTable(spectrumFile(lamp_file));
  const test::ReferenceTable cc = test::readReferenceTable(spectrumFile("colorchecker_reflectance.csv"));
  const size_t patch = cc.column(kPatch);
  const auto s = [&](double nm) { return lamp.at(nm, 1, false); };
  const double numerator =
      test::trapezoidCmf(rad::test::testData(), [&](double nm) { return s(nm) / (1.0 - cc.at(nm, patch, true)); }).y;
  const double denominator = test::trapezoidCmf(rad::test::testData(), s).y;
  const double area = 2.0 * (kRoom.x * kRoom.y + kRoom.x * kRoom.z + kRoom.y * kRoom.z);
  return kFlux / area * numerator / denominator;
}

struct EnclosureBake {
  std::string representation;
  std::string reason;
  double mean_lux = 0.0;
  size_t group_solves = 0;
};

// The bake's solve, as engine/bake.cpp runs it: plan, RGB projections, luminance solve, and
// the channel solves when the plan is spectral.
EnclosureBake bakeEnclosure(const std::string& lamp_file, SpectralChoice choice, BasisKind basis = BasisKind::haar) {
  Scene scene;
  const uint32_t m = rad::test::addMaterial(scene, 0.5);
  scene.materials[m].name = "patch";
  rad::test::addClosedBox(scene, {0, 0, 0}, kRoom, m);
  PunctualLight light = rad::test::pointLight({1.7, 2.1, 3.2}, kFlux / (4.0 * std::numbers::pi));
  light.name = "lamp";
  scene.lights.push_back(light);

  BakeOptions options;
  options.residual = 1e-3;
  // The mean is a global balance: a coarse mesh and one pass answer it (as in FluxBalance).
  options.oracle_tolerance = 2e-3;
  options.passes = 1;
  options.spectral = choice;
  options.basis = basis;
  options.spectra = {{SpectrumAssignment::Target::material, "patch", spectrumFile("colorchecker_reflectance.csv"), kPatch},
                     {SpectrumAssignment::Target::light, "lamp", spectrumFile(lamp_file), ""}};
  const SpectralPlan plan = planSpectra(scene, options);
  applyRgbProjections(scene, plan);
  const bool spectral = plan.basis.representation() != Representation::rgb;
  std::optional<SpectralScene> coefficients;
  if (spectral) coefficients = spectralScene(scene, plan);

  const std::vector<Polygon> polygons = mergeCoplanarTriangles(scene);
  const EmbreeScene vis(scene, polygons);
  storage::MemoryStore store;
  ShootingSolver solver(scene, polygons, vis, store, options);
  const SolveStats stats = solver.solve();
  EXPECT_TRUE(stats.converged);
  EnclosureBake out{plan.basis.name(), plan.reason, 0.0, 0};
  if (spectral) {
    const ChannelSolveStats channels = solveChannels(scene, polygons, vis, store, options, *coefficients, solver.solution(), 0.0);
    EXPECT_TRUE(channels.total.converged);
    EXPECT_LT(channels.total.max_closure_deficit, 0.01);
    EXPECT_LE(channels.total.max_raw_form_factor_sum, 1.01);
    out.group_solves = channels.group_solves;
  }
  out.mean_lux = rad::test::meanLeafLux(solver.solution(), polygons);
  return out;
}

void report(const std::string& lamp, const std::string& what, double value, double reference) {
  std::cout << "enclosure " << lamp << " / " << kPatch << ": " << what << " " << value << " lx, reference "
            << reference << " lx, off by " << 100.0 * (value / reference - 1.0) << "%\n";
  ::testing::Test::RecordProperty(lamp + "_" + what + "_error_percent", std::to_string(100.0 * (value / reference - 1.0)));
}

class Enclosure : public ::testing::TestWithParam<const char*> {};

TEST_P(Enclosure, MeanIlluminanceMatchesTheSpectralIdentity) {
  const std::string lamp = GetParam();
  const double reference = referenceMeanLux(lamp);

  const EnclosureBake planned = bakeEnclosure(lamp, SpectralChoice::automatic);
  std::cout << "plan: " << planned.reason << " (" << planned.group_solves << " channel-group solves)\n";
  report(lamp, planned.representation + "(plan)", planned.mean_lux, reference);
  EXPECT_NEAR(planned.mean_lux / reference, 1.0, 0.02);

  // Bands are the representation for any spectrum: they must meet the identity too.
  if (planned.representation != "bands") {
    const EnclosureBake bands = bakeEnclosure(lamp, SpectralChoice::bands);
    std::cout << "bands: " << bands.group_solves << " channel-group solves\n";
    report(lamp, "bands", bands.mean_lux, reference);
    EXPECT_NEAR(bands.mean_lux / reference, 1.0, 0.02);
  }

  // What a cheaper representation would have answered: printed, for the record.
  const EnclosureBake rgb = bakeEnclosure(lamp, SpectralChoice::rgb);
  report(lamp, "rgb", rgb.mean_lux, reference);
  try {
    const EnclosureBake four = bakeEnclosure(lamp, SpectralChoice::four_sample);
    report(lamp, "four_sample", four.mean_lux, reference);
  } catch (const InputError& e) {
    std::cout << "enclosure " << lamp << ": four_sample cannot run: " << e.what() << "\n";
  }
}

// The channel solves reload the luminance solve's M3 hierarchies (coefficients and all) and add
// up each group's polynomials: the identity holds in the quadratic basis too.
TEST(EnclosureQuadratic, MeanIlluminanceMatchesTheSpectralIdentity) {
  const std::string lamp = "lamp_low_pressure_sodium.csv";
  const EnclosureBake planned = bakeEnclosure(lamp, SpectralChoice::automatic, BasisKind::quadratic);
  report(lamp, planned.representation + "(plan, quadratic)", planned.mean_lux, referenceMeanLux(lamp));
  EXPECT_GT(planned.group_solves, 0u);
  EXPECT_NEAR(planned.mean_lux / referenceMeanLux(lamp), 1.0, 0.02);
}

INSTANTIATE_TEST_SUITE_P(Lamps, Enclosure, ::testing::Values("lamp_incandescent.csv", "lamp_low_pressure_sodium.csv"),
                         [](const auto& info) {
                           std::string name = info.param;
                           return name.substr(0, name.find('.'));
                         });

}  // namespace
}  // namespace rad::spectral
