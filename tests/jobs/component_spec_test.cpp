// Components with parameters in the job spec (engine/components, jobs/job_spec): a component is
// a name or {"type": NAME, PARAMETER: NUMBER}; the flat keys of version 1 keep working.
#include "engine/components.h"
#include "engine/core/types.h"
#include "jobs/job_spec.h"
#include "tests/jobs/spec_files.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace rad::jobs {
namespace {

namespace fs = std::filesystem;

fs::path writeSpec(const std::string& test, const std::string& text) { return test::writeSpec("component_spec_" + test, text); }
std::string errorOf(const std::string& test, const std::string& text) { return test::specErrorOf("component_spec_" + test, text); }

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(ComponentSpec, ObjectsSetTheSameOptionsAsFlatKeys) {
  const BakeOptions defaults;
  const BakeOptions objects = readJobSpecFile(writeSpec("objects", R"({
    "basis": {"type": "haar"}, "visibility": {"type": "embree"},
    "links": {"type": "top", "link_rays": 512},
    "solver": {"type": "shooting", "residual": 0.02, "passes": 3, "time_limit_s": 60},
    "oracle": {"tolerance": 1e-3, "min_element_size": 0.05},
    "spectral": {"type": "bands", "bands": 41} })")).options;
  const BakeOptions flat = readJobSpecFile(writeSpec("flat", R"({
    "basis": "haar", "visibility": "embree", "links": "top", "link_rays": 512,
    "solver": "shooting", "residual": 0.02, "passes": 3, "time_limit_s": 60,
    "oracle_tolerance": 1e-3, "min_element_size": 0.05, "spectral": "bands", "bands": 41 })")).options;
  for (const BakeOptions* o : {&objects, &flat}) {
    EXPECT_EQ(o->link_rays, 512);
    EXPECT_DOUBLE_EQ(residualOf(*o), 0.02);
    EXPECT_EQ(o->passes, 3);
    EXPECT_DOUBLE_EQ(o->time_limit_s, 60.0);
    EXPECT_DOUBLE_EQ(o->oracle_tolerance, 1e-3);
    EXPECT_DOUBLE_EQ(o->min_element_size, 0.05);
    EXPECT_EQ(o->spectral, SpectralChoice::bands);
    EXPECT_EQ(o->bands, 41);
  }
  EXPECT_NE(defaults.link_rays, 512) << "the test would not see the parameter take effect";
  EXPECT_NE(defaults.oracle_tolerance, 1e-3);
}

TEST(ComponentSpec, ATypeLessObjectKeepsTheDefaultName) {
  const BakeOptions o = readJobSpecFile(writeSpec("typeless", R"({"solver": {"residual": 0.5}})")).options;
  EXPECT_EQ(o.solver, SolverKind::shooting);
  EXPECT_DOUBLE_EQ(residualOf(o), 0.5);
}

TEST(ComponentSpec, UnknownParameterListsTheValidOnes) {
  const std::string oracle = errorOf("unknown_parameter", R"({"oracle": {"tolerence": 1e-3}})");
  EXPECT_TRUE(contains(oracle, ": oracle: unknown parameter 'tolerence' (valid: tolerance, min_element_size)")) << oracle;
  const std::string solver = errorOf("unknown_solver_parameter", R"({"solver": {"type": "shooting", "residul": 0.1}})");
  EXPECT_TRUE(contains(solver, ": solver: unknown parameter 'residul' (valid: residual, passes, time_limit_s, checkpoint_interval_s)")) << solver;
  // A name without parameters says so.
  const std::string embree = errorOf("parameter_of_embree", R"({"visibility": {"type": "embree", "voxel_size": 2}})");
  EXPECT_TRUE(contains(embree, ": visibility: unknown parameter 'voxel_size' (valid: none")) << embree;
}

TEST(ComponentSpec, UnknownNameListsTheAvailableOnes) {
  const std::string message = errorOf("unknown_name", R"({"visibility": {"type": "raymarch"}})");
  EXPECT_TRUE(contains(message, ": visibility: 'raymarch' is not available (available: " +
                                    joinedNames(componentNames("visibility")) + ")"))
      << message;
  const std::string type = errorOf("type_not_string", R"({"solver": {"type": 3}})");
  EXPECT_TRUE(contains(type, ": solver.type: expected a string, got number")) << type;
}

TEST(ComponentSpec, BadParameterValuesNameTheKey) {
  const std::string range = errorOf("bad_value", R"({"solver": {"residual": 2}})");
  EXPECT_TRUE(contains(range, ": solver.residual: must be in (0, 1], got 2")) << range;
  const std::string whole = errorOf("not_whole", R"({"links": {"link_rays": 10.5}})");
  EXPECT_TRUE(contains(whole, ": links.link_rays: must be a whole number, got 10.5")) << whole;
  const std::string text = errorOf("not_number", R"({"oracle": {"tolerance": "fine"}})");
  EXPECT_TRUE(contains(text, ": oracle.tolerance: expected a number, got string")) << text;
  const std::string negative = errorOf("negative", R"({"oracle": {"min_element_size": -1}})");
  EXPECT_TRUE(contains(negative, ": oracle.min_element_size: must not be negative, got -1")) << negative;
}

TEST(ComponentSpec, AnOptionGivenFlatAndAsAParameterIsRefused) {
  const std::string message = errorOf("twice", R"({"residual": 0.1, "solver": {"residual": 0.2}})");
  EXPECT_TRUE(contains(message, "sets the same option as")) << message;
}

TEST(ComponentSpec, TheRegistryAcceptsWhatItLists) {
  // Every listed name can be chosen and every listed parameter set to a value in range.
  for (const auto kind : componentKinds())
    for (const auto name : componentNames(kind)) {
      BakeOptions o;
      selectComponent(o, kind, name);
      // An alias (m1 for haar) reports the name it stands for, which selects the same.
      BakeOptions again;
      selectComponent(again, kind, selectedComponent(o, kind));
      EXPECT_EQ(selectedComponent(again, kind), selectedComponent(o, kind)) << name;
      for (const auto& p : componentParameters(kind, name)) {
        const double value = numberOption(BakeOptions{}, p.option);
        const double in_range = std::isfinite(value) && value > 0.0 ? value : 1.0;
        EXPECT_NO_THROW(setComponentParameter(o, kind, name, p.name, in_range)) << kind << "." << p.name;
        EXPECT_DOUBLE_EQ(numberOption(o, p.option), in_range);
      }
    }
}

}  // namespace
}  // namespace rad::jobs
