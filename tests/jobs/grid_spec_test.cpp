// jobs/grid_spec: the job spec's lighting keys, and their one-line errors.
#include "jobs/grid_spec.h"

#include "jobs/job_spec.h"
#include "tests/jobs/spec_files.h"

#include <gtest/gtest.h>

#include <string>

namespace rad::jobs {
namespace {

std::string errorOf(const std::string& test, const std::string& text) { return test::specErrorOf("grid_spec_" + test, text); }

bool says(const std::string& message, const std::string& what) {
  return message.find(what) != std::string::npos;
}

TEST(GridSpec, ReadsTheLightingKeys) {
  const auto path = test::writeSpec("grid_spec_reads", R"({
    "maintenance_factor": 0.67,
    "automatic_grids": {"height_m": 0.75, "wall_band_m": 0.3},
    "grids": [
      {"name": "desk", "origin": [1, 0.75, 2], "u": [1.6, 0, 0], "v": [0, 0, 0.8], "task_area": true, "surrounding_m": 0.6, "room": "office"},
      {"name": "board", "kind": "vertical", "origin": [0, 1, 0], "u": [0, 0, 3], "v": [0, 1.2, 0], "spacing_m": [0.2, 0.3]},
      {"name": "faces", "kind": "cylindrical", "origin": [0, 1.2, 0], "u": [4, 0, 0], "v": [0, 0, 4], "spacing_m": 0.5}
    ]})");
  const LightingOptions o = readJobSpecFile(path).options.lighting;
  EXPECT_DOUBLE_EQ(o.maintenance_factor, 0.67);
  EXPECT_TRUE(o.automatic_grids);
  EXPECT_DOUBLE_EQ(o.work_plane_height_m, 0.75);
  EXPECT_DOUBLE_EQ(o.wall_band_m, 0.3);
  ASSERT_EQ(o.grids.size(), 3u);
  EXPECT_TRUE(o.grids[0].task_area);
  EXPECT_DOUBLE_EQ(o.grids[0].surrounding_m, 0.6);
  EXPECT_EQ(o.grids[0].room, "office");
  EXPECT_FALSE(o.grids[0].spacing_u.has_value());
  EXPECT_EQ(o.grids[1].kind, GridKind::vertical);
  EXPECT_DOUBLE_EQ(*o.grids[1].spacing_v, 0.3);
  EXPECT_EQ(o.grids[2].kind, GridKind::cylindrical);
  EXPECT_DOUBLE_EQ(*o.grids[2].spacing_u, 0.5);
}

TEST(GridSpec, DefaultsAreEn12464s) {
  const LightingOptions o = readJobSpecFile(test::writeSpec("grid_spec_defaults", "{}")).options.lighting;
  EXPECT_DOUBLE_EQ(o.maintenance_factor, 0.8);
  EXPECT_TRUE(o.automatic_grids);
  EXPECT_DOUBLE_EQ(o.work_plane_height_m, 0.8);
  EXPECT_DOUBLE_EQ(o.wall_band_m, 0.5);
  EXPECT_FALSE(readJobSpecFile(test::writeSpec("grid_spec_off", R"({"automatic_grids": false})")).options.lighting.automatic_grids);
}

TEST(GridSpec, BadValuesAreNamedInOneLine) {
  EXPECT_TRUE(says(errorOf("mf_range", R"({"maintenance_factor": 1.5})"), "maintenance_factor: must be positive and at most 1"));
  EXPECT_TRUE(says(errorOf("mf_type", R"({"maintenance_factor": "high"})"), "maintenance_factor: expected a number"));
  EXPECT_TRUE(says(errorOf("auto_type", R"({"automatic_grids": 3})"), "automatic_grids: expected true, false or"));
  EXPECT_TRUE(says(errorOf("auto_key", R"({"automatic_grids": {"spacing": 1}})"), "automatic_grids.spacing: unknown key"));
  EXPECT_TRUE(says(errorOf("auto_height", R"({"automatic_grids": {"height_m": -1}})"), "automatic_grids.height_m: must lie in [0, 10]"));
  EXPECT_TRUE(says(errorOf("grids_type", R"({"grids": {}})"), "grids: expected an array"));
  EXPECT_TRUE(says(errorOf("grid_type", R"({"grids": [3]})"), "grids[0]: expected an object"));
  const std::string a = R"("origin": [0, 0.8, 0], "u": [2, 0, 0], "v": [0, 0, 2])";
  EXPECT_TRUE(says(errorOf("name", R"({"grids": [{)" + a + "}]}"), "grids[0].name: missing"));
  EXPECT_TRUE(says(errorOf("dup", R"({"grids": [{"name": "a", )" + a + R"(}, {"name": "a", )" + a + "}]}"),
                   "grids[1].name: 'a' names another grid too"));
  EXPECT_TRUE(says(errorOf("key", R"({"grids": [{"name": "a", "colour": 1, )" + a + "}]}"), "grids[0].colour: unknown key"));
  EXPECT_TRUE(says(errorOf("kind", R"({"grids": [{"name": "a", "kind": "spherical", )" + a + "}]}"),
                   "grids[0].kind: must be \"horizontal\", \"vertical\" or \"cylindrical\""));
  EXPECT_TRUE(says(errorOf("origin", R"({"grids": [{"name": "a", "origin": [0, 1], "u": [2, 0, 0], "v": [0, 0, 2]}]})"),
                   "grids[0].origin: expected [x, y, z]"));
  EXPECT_TRUE(says(errorOf("zero", R"({"grids": [{"name": "a", "origin": [0, 1, 0], "u": [0, 0, 0], "v": [0, 0, 2]}]})"),
                   "grids[0].u: its length must be positive"));
  EXPECT_TRUE(says(errorOf("skew", R"({"grids": [{"name": "a", "origin": [0, 1, 0], "u": [2, 0, 0], "v": [1, 0, 2]}]})"),
                   "grids[0].v: must be perpendicular to u"));
  EXPECT_TRUE(says(errorOf("tilted", R"({"grids": [{"name": "a", "origin": [0, 1, 0], "u": [2, 1, 0], "v": [0, 0, 2]}]})"),
                   "grids[0].u: a horizontal grid's sides must be horizontal"));
  EXPECT_TRUE(says(errorOf("flat_vertical", R"({"grids": [{"name": "a", "kind": "vertical", )" + a + "}]}"),
                   "grids[0].u: a vertical grid's sides must span a vertical plane"));
  EXPECT_TRUE(says(errorOf("spacing", R"({"grids": [{"name": "a", "spacing_m": 0, )" + a + "}]}"),
                   "grids[0].spacing_m: must be positive"));
  EXPECT_TRUE(says(errorOf("points", R"({"grids": [{"name": "a", "spacing_m": 0.001, )" + a + "}]}"),
                   "grids[0].spacing_m: gives 2000 x 2000 points, more than 1000000"));
  EXPECT_TRUE(says(errorOf("band", R"({"grids": [{"name": "a", "surrounding_m": 1, )" + a + "}]}"),
                   "grids[0].surrounding_m: only a task area"));
}

}  // namespace
}  // namespace rad::jobs
