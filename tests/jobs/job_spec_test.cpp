// jobs/job_spec: the JSON job spec and the option checks the command line shares with it.
#include "jobs/job_spec.h"

#include "engine/core/types.h"
#include "tests/jobs/spec_files.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace rad::jobs {
namespace {

namespace fs = std::filesystem;

fs::path writeSpec(const std::string& test, const std::string& text) { return test::writeSpec("job_spec_" + test, text); }
std::string errorOf(const std::string& test, const std::string& text) { return test::specErrorOf("job_spec_" + test, text); }

TEST(JobSpec, ReadsEveryKey) {
  const fs::path path = writeSpec("every_key", R"({
    "basis": "haar", "visibility": "embree", "links": "top", "solver": "shooting",
    "residual": 0.04, "time_limit_s": 30, "threads": 3, "texel_size": 0.02,
    "oracle_tolerance": 1e-3, "min_element_size": 0.01, "link_rays": 512, "passes": 3,
    "points": "grid/points.csv", "input_geometry": "triangles" })");
  const JobSpec spec = readJobSpecFile(path);
  EXPECT_EQ(spec.options.basis, BasisKind::haar);
  EXPECT_EQ(spec.options.input_geometry, InputGeometry::triangles);
  EXPECT_DOUBLE_EQ(residualOf(spec.options), 0.04);
  EXPECT_DOUBLE_EQ(spec.options.time_limit_s, 30.0);
  EXPECT_EQ(spec.options.threads, 3);
  EXPECT_DOUBLE_EQ(spec.options.texel_size, 0.02);
  EXPECT_DOUBLE_EQ(spec.options.oracle_tolerance, 1e-3);
  EXPECT_DOUBLE_EQ(spec.options.min_element_size, 0.01);
  EXPECT_EQ(spec.options.link_rays, 512);
  EXPECT_EQ(spec.options.passes, 3);
  ASSERT_TRUE(spec.points.has_value());
  EXPECT_EQ(*spec.points, path.parent_path() / "grid/points.csv") << "relative to the spec file";
}

TEST(JobSpec, ReadsTheVisibilityComponentAndItsVoxelSize) {
  const JobSpec spec = readJobSpecFile(writeSpec("visibility", R"({"visibility": "hybrid", "voxel_size": 0.05})"));
  EXPECT_EQ(spec.options.visibility, VisibilityKind::hybrid);
  EXPECT_DOUBLE_EQ(spec.options.voxel_size, 0.05);
  EXPECT_EQ(readJobSpecFile(writeSpec("voxel", R"({"visibility": "voxel"})")).options.visibility, VisibilityKind::voxel);
  EXPECT_NE(errorOf("bad_voxel_size", R"({"voxel_size": -1})").find("voxel_size"), std::string::npos);
  EXPECT_NE(errorOf("bad_visibility", R"({"visibility": "zbuffer"})").find("embree, voxel, hybrid"), std::string::npos);
}

TEST(JobSpec, ReadsLightsAndSky) {
  const fs::path path = writeSpec("lights_sky", R"({
    "lights": {"Lamp.001": "ies/downlight.IES", "Wall washer": "/abs/washer.ldt"},
    "sky": {"type": "cie_overcast", "horizontal_illuminance_lux": 10000} })");
  const JobSpec spec = readJobSpecFile(path);
  ASSERT_EQ(spec.options.light_files.size(), 2u);
  EXPECT_EQ(spec.options.light_files[0].node, "Lamp.001");
  EXPECT_EQ(spec.options.light_files[0].file, path.parent_path() / "ies/downlight.IES") << "relative to the spec file";
  EXPECT_EQ(spec.options.light_files[1].file, fs::path("/abs/washer.ldt"));
  EXPECT_DOUBLE_EQ(spec.options.sky_horizontal_illuminance_lux, 10000.0);
}

TEST(JobSpec, BadLightsAndSkyAreNamed) {
  EXPECT_NE(errorOf("lights_type", R"({"lights": ["a.ies"]})").find("lights: expected an object"), std::string::npos);
  EXPECT_NE(errorOf("lights_file", R"({"lights": {"lamp": 3}})").find("lights.lamp: expected a string"), std::string::npos);
  EXPECT_NE(errorOf("lights_ext", R"({"lights": {"lamp": "a.txt"}})").find("lights.lamp: 'a.txt' is not an .ies or .ldt file"),
            std::string::npos);
  EXPECT_NE(errorOf("sky_type", R"({"sky": {"type": "clear", "horizontal_illuminance_lux": 1}})").find("sky.type"), std::string::npos);
  EXPECT_NE(errorOf("sky_lux", R"({"sky": {"type": "cie_overcast", "horizontal_illuminance_lux": -5}})")
                .find("sky.horizontal_illuminance_lux: must be a positive finite number, got -5"),
            std::string::npos);
  EXPECT_NE(errorOf("sky_key", R"({"sky": {"type": "cie_overcast", "horizontal_illuminance_lux": 5, "turbidity": 2}})")
                .find("sky.turbidity: unknown key"),
            std::string::npos);
}

TEST(JobSpec, ReadsLightGroups) {
  const JobSpec spec = readJobSpecFile(
      writeSpec("light_groups", R"({"light_groups": {"perimeter": ["Row 1", "Row 2"], "daylight": ["sky"]}})"));
  const LightGroupOptions& g = spec.options.light_groups;
  EXPECT_FALSE(g.from_extras);
  ASSERT_EQ(g.groups.size(), 2u);
  EXPECT_EQ(g.groups[0].name, "daylight");  // by name
  EXPECT_EQ(g.groups[0].members, std::vector<std::string>{"sky"});
  EXPECT_EQ(g.groups[1].name, "perimeter");
  EXPECT_EQ(g.groups[1].members, (std::vector<std::string>{"Row 1", "Row 2"}));
  EXPECT_TRUE(readJobSpecFile(writeSpec("light_groups_extras", R"({"light_groups": "extras"})")).options.light_groups.from_extras);
  EXPECT_FALSE(readJobSpecFile(writeSpec("no_light_groups", "{}")).options.light_groups.enabled());
}

TEST(JobSpec, BadLightGroupsAreNamed) {
  EXPECT_NE(errorOf("lg_string", R"({"light_groups": "all"})").find("light_groups: expected \"extras\""), std::string::npos);
  EXPECT_NE(errorOf("lg_empty", R"({"light_groups": {}})").find("light_groups: expected \"extras\" or a non-empty object"),
            std::string::npos);
  EXPECT_NE(errorOf("lg_name", R"({"light_groups": {"../up": ["a"]}})").find("light_groups.../up: a group name is 1 to 64"),
            std::string::npos);
  EXPECT_NE(errorOf("lg_members", R"({"light_groups": {"a": []}})").find("light_groups.a: expected a non-empty list"),
            std::string::npos);
  EXPECT_NE(errorOf("lg_member", R"({"light_groups": {"a": ["x", 3]}})").find("light_groups.a: a member must be a non-empty string, got 3"),
            std::string::npos);
}

TEST(JobSpec, ReadsLightScenesAndNamesBadOnes) {
  const JobSpec spec = readJobSpecFile(writeSpec(
      "light_scenes", R"({"light_groups": {"a": ["x"]}, "light_scenes": {"evening": {"a": 0.3, "default": 1}}})"));
  ASSERT_EQ(spec.options.light_groups.scenes.size(), 1u);
  EXPECT_EQ(spec.options.light_groups.scenes[0].name, "evening");
  EXPECT_EQ(spec.options.light_groups.scenes[0].weights,
            (std::vector<std::pair<std::string, double>>{{"a", 0.3}, {"default", 1.0}}));
  EXPECT_NE(errorOf("ls_weight", R"({"light_scenes": {"evening": {"a": -1}}})").find("light_scenes.evening.a: expected a finite weight of at least 0, got -1"),
            std::string::npos);
  EXPECT_NE(errorOf("ls_empty", R"({"light_scenes": {"evening": {}}})").find("light_scenes.evening: expected a non-empty object"),
            std::string::npos);
}

TEST(OptionChecks, LightAssignmentIsNodeEqualsPhotometricFile) {
  const LightFile l = parseLightAssignment("Lamp=a=b.ldt");
  EXPECT_EQ(l.node, "Lamp");
  EXPECT_EQ(l.file, fs::path("a=b.ldt"));
  EXPECT_THROW(parseLightAssignment("Lamp"), OptionValueError);
  EXPECT_THROW(parseLightAssignment("=a.ies"), OptionValueError);
  EXPECT_THROW(parseLightAssignment("Lamp="), OptionValueError);
  EXPECT_THROW(parseLightAssignment("Lamp=a.csv"), OptionValueError);
}

TEST(JobSpec, KeepsDefaultsForKeysNotGiven) {
  BakeOptions defaults;
  defaults.link_rays = 77;
  defaults.residual = 0.2;
  const JobSpec spec = readJobSpecFile(writeSpec("defaults", R"({"residual": 0.03})"), defaults);
  EXPECT_DOUBLE_EQ(residualOf(spec.options), 0.03);
  EXPECT_EQ(spec.options.link_rays, 77);
  EXPECT_FALSE(spec.points.has_value());
}

TEST(JobSpec, AbsolutePointsPathIsKept) {
  const JobSpec spec = readJobSpecFile(writeSpec("absolute", R"({"points": "/data/p.csv"})"));
  ASSERT_TRUE(spec.points.has_value());
  EXPECT_EQ(*spec.points, fs::path("/data/p.csv"));
}

TEST(JobSpec, UnknownKeyIsNamed) {
  const std::string message = errorOf("unknown", R"({"residual": 0.1, "resdiual": 0.1})");
  EXPECT_NE(message.find(": resdiual: unknown key"), std::string::npos) << message;
}

TEST(JobSpec, WrongTypeIsNamed) {
  const std::string message = errorOf("wrong_type", R"({"threads": "four"})");
  EXPECT_NE(message.find(": threads: expected a number, got string"), std::string::npos)
      << message;
  const std::string choice = errorOf("wrong_type_choice", R"({"basis": 1})");
  EXPECT_NE(choice.find(": basis: expected a string, got number"), std::string::npos) << choice;
}

TEST(JobSpec, UnavailableChoiceListsTheAvailableOnes) {
  const std::string message = errorOf("choice", R"({"basis": "cubic"})");
  EXPECT_NE(message.find("basis: 'cubic' is not available (available: haar, linear, quadratic, m1, m2, m3)"),
            std::string::npos)
      << message;
}

TEST(JobSpec, BasesByNameOrBySeedName) {
  const struct {
    const char* name;
    BasisKind kind;
  } cases[] = {{"haar", BasisKind::haar},   {"m1", BasisKind::haar},   {"linear", BasisKind::linear},
               {"m2", BasisKind::linear},   {"quadratic", BasisKind::quadratic}, {"m3", BasisKind::quadratic}};
  for (const auto& c : cases) {
    const JobSpec spec = readJobSpecFile(writeSpec(std::string("basis_") + c.name,
                                                   std::string(R"({"basis": ")") + c.name + R"("})"));
    EXPECT_EQ(spec.options.basis, c.kind) << c.name;
  }
}

TEST(JobSpec, StripAspectIsZeroOrAtLeastOne) {
  EXPECT_DOUBLE_EQ(readJobSpecFile(writeSpec("strip_6", R"({"strip_aspect": 6})")).options.strip_aspect, 6.0);
  EXPECT_DOUBLE_EQ(readJobSpecFile(writeSpec("strip_0", R"({"strip_aspect": 0})")).options.strip_aspect, 0.0);
  EXPECT_DOUBLE_EQ(readJobSpecFile(writeSpec("strip_default", R"({})")).options.strip_aspect, 4.0);
  EXPECT_NE(errorOf("strip_half", R"({"strip_aspect": 0.5})").find("strip_aspect: must be 0 (quadtree only) or at least 1"),
            std::string::npos);
}

TEST(JobSpec, OutOfRangeNumbersAreRefused) {
  EXPECT_NE(errorOf("negative_residual", R"({"residual": -0.1})").find("residual: must be"),
            std::string::npos);
  EXPECT_NE(errorOf("zero_time", R"({"time_limit_s": 0})").find("time_limit_s: must be positive"),
            std::string::npos);
  EXPECT_NE(errorOf("fractional_threads", R"({"threads": 2.5})").find("whole number"),
            std::string::npos);
  EXPECT_NE(errorOf("zero_rays", R"({"link_rays": 0})").find("link_rays: must be positive"),
            std::string::npos);
}

TEST(JobSpec, InvalidJsonGivesTheParsePosition) {
  const std::string message = errorOf("bad_json", "{\n  \"residual\": 0.1,\n  oops\n}");
  EXPECT_NE(message.find("invalid JSON"), std::string::npos) << message;
  EXPECT_NE(message.find("line 3"), std::string::npos) << message;
}

TEST(JobSpec, TopLevelMustBeAnObject) {
  EXPECT_NE(errorOf("array", "[1, 2]").find("must be a JSON object"), std::string::npos);
}

TEST(JobSpec, MissingFileIsAnInputError) {
  EXPECT_THROW(readJobSpecFile(test::freshTempDir("job_spec_missing") / "none.json"), InputError);
}

TEST(JobSpec, SpectraRelativeToTheSpecFile) {
  const fs::path path = writeSpec("spectra", R"({
    "spectra": {"material:wall": "paint.csv", "light:Lamp": "/abs/sodium.csv",
                "material:floor": "cc.csv#dark skin"},
    "spectral": "bands", "bands": 41 })");
  const JobSpec spec = readJobSpecFile(path);
  EXPECT_EQ(spec.options.spectral, SpectralChoice::bands);
  EXPECT_EQ(spec.options.bands, 41);
  ASSERT_EQ(spec.options.spectra.size(), 3u);
  const auto find = [&](const std::string& key) {
    for (const auto& a : spec.options.spectra)
      if (a.key() == key) return a;
    ADD_FAILURE() << "no " << key;
    return SpectrumAssignment{};
  };
  EXPECT_EQ(find("material:wall").file, path.parent_path() / "paint.csv");
  EXPECT_EQ(find("material:wall").target, SpectrumAssignment::Target::material);
  EXPECT_EQ(find("light:Lamp").file, fs::path("/abs/sodium.csv"));
  EXPECT_EQ(find("light:Lamp").target, SpectrumAssignment::Target::light);
  EXPECT_EQ(find("material:floor").column, "dark skin");
  EXPECT_EQ(find("material:floor").file, path.parent_path() / "cc.csv");
}

TEST(JobSpec, BadSpectraAreNamed) {
  EXPECT_NE(errorOf("spectra_type", R"({"spectra": ["a.csv"]})").find(": spectra: expected an object"), std::string::npos);
  EXPECT_NE(errorOf("spectra_target", R"({"spectra": {"wall": "a.csv"}})")
                .find(": spectra: 'wall': expected material:NAME or light:NAME"),
            std::string::npos);
  EXPECT_NE(errorOf("spectra_value", R"({"spectra": {"light:L": 3}})").find(": spectra: light:L: expected a string"),
            std::string::npos);
  EXPECT_NE(errorOf("spectra_empty_name", R"({"spectra": {"material:": "a.csv"}})").find("the name is empty"),
            std::string::npos);
  EXPECT_NE(errorOf("spectral_choice", R"({"spectral": "many"})")
                .find("spectral: 'many' is not available (available: auto, rgb, four_sample, bands)"),
            std::string::npos);
  EXPECT_NE(errorOf("one_band", R"({"bands": 1})").find("bands: must be at least 2, got 1"), std::string::npos);
  EXPECT_NE(errorOf("half_band", R"({"bands": 40.5})").find("bands: must be a whole number"), std::string::npos);
}

TEST(OptionChecks, ALaterSpectrumForTheSameTargetReplacesTheEarlier) {
  BakeOptions options;
  setSpectrum(options, parseSpectrumAssignment("light:L", "a.csv"));
  setSpectrum(options, parseSpectrumAssignment("material:L", "b.csv"));
  setSpectrum(options, parseSpectrumAssignment("light:L", "c.csv#x"));
  ASSERT_EQ(options.spectra.size(), 2u);
  EXPECT_EQ(options.spectra.back().file, fs::path("c.csv"));
  EXPECT_EQ(options.spectra.back().column, "x");
  EXPECT_THROW(parseSpectrumAssignment("light:L", "c.csv#"), OptionValueError);
  EXPECT_THROW(parseSpectrumAssignment("sky:L", "c.csv"), OptionValueError);
}

TEST(OptionChecks, SetNumberOptionRefusesNonFiniteValues) {
  BakeOptions options;
  EXPECT_THROW(setNumberOption(options, "texel_size", std::nan("")), OptionValueError);
  EXPECT_THROW(setNumberOption(options, "residual", 1.5), OptionValueError);
  EXPECT_THROW(setNumberOption(options, "no_such_option", 1.0), std::invalid_argument);
  setNumberOption(options, "texel_size", 0.0);  // 0: pick from the scene
  EXPECT_DOUBLE_EQ(options.texel_size, 0.0);
}

TEST(OptionChecks, AvailableChoicesAreWhatTheEngineSupports) {
  EXPECT_EQ(availableChoices("basis"),
            (std::vector<std::string_view>{"haar", "linear", "quadratic", "m1", "m2", "m3"}));
  EXPECT_EQ(availableChoices("visibility"), (std::vector<std::string_view>{"embree", "voxel", "hybrid"}));
  EXPECT_EQ(availableChoices("links"), (std::vector<std::string_view>{"none", "top", "all"}));
  EXPECT_EQ(availableChoices("solver"), (std::vector<std::string_view>{"shooting", "gathering"}));
}

TEST(OptionChecks, LinkPolicyAndSolverAreSetByName) {
  BakeOptions options;
  setChoiceOption(options, "links", "all");
  EXPECT_EQ(options.links, LinkPolicy::all);
  setChoiceOption(options, "links", "none");
  EXPECT_EQ(options.links, LinkPolicy::none);
  setChoiceOption(options, "solver", "gathering");
  EXPECT_EQ(options.solver, SolverKind::gathering);
  EXPECT_THROW(setChoiceOption(options, "solver", "jacobi"), OptionValueError);
  setNumberOption(options, "max_links", 1000.0);
  EXPECT_EQ(options.max_links, 1000u);
  EXPECT_THROW(setNumberOption(options, "max_links", 0.5), OptionValueError);
}

}  // namespace
}  // namespace rad::jobs
