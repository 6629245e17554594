// The job spec's lightmap keys: texel_density (texel_size's inverse, never both) and
// lightmap_checker and directional_lightmaps.
#include "jobs/job_spec.h"

#include "tests/jobs/spec_files.h"

#include <gtest/gtest.h>

#include <string>

namespace rad::jobs {
namespace {

std::string errorOf(const std::string& test, const std::string& text) { return test::specErrorOf("lightmap_spec_" + test, text); }

TEST(LightmapSpec, ReadsTexelDensityAndTheChecker) {
  const JobSpec spec =
      readJobSpecFile(test::writeSpec("lightmap_spec_keys", R"({"texel_density": 40, "lightmap_checker": true, "directional_lightmaps": true})"));
  EXPECT_DOUBLE_EQ(spec.options.texel_density, 40.0);
  EXPECT_DOUBLE_EQ(spec.options.texel_size, 0.0);
  EXPECT_TRUE(spec.options.lightmap_checker);
  EXPECT_TRUE(spec.options.directional_lightmaps);
  const JobSpec plain = readJobSpecFile(test::writeSpec("lightmap_spec_default", "{}"));
  EXPECT_FALSE(plain.options.lightmap_checker);
  EXPECT_FALSE(plain.options.directional_lightmaps);
}

TEST(LightmapSpec, TexelSizeAndDensityTogetherAreRefusedInEitherOrder) {
  for (const char* text : {R"({"texel_size": 0.025, "texel_density": 40})", R"({"texel_density": 40, "texel_size": 0.025})"}) {
    const std::string error = errorOf("both", text);
    EXPECT_NE(error.find("lightmap_spec_both"), std::string::npos) << error;
    EXPECT_NE(error.find("texel_density (texels per metre) is the inverse of texel_size (metres), give one"),
              std::string::npos) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos);
  }
}

TEST(LightmapSpec, BadValuesNameTheKey) {
  EXPECT_NE(errorOf("negative", R"({"texel_density": -1})").find("texel_density: must not be negative"), std::string::npos);
  EXPECT_NE(errorOf("string", R"({"texel_density": "40"})").find("texel_density: expected a number"), std::string::npos);
  EXPECT_NE(errorOf("checker", R"({"lightmap_checker": 1})").find("lightmap_checker: expected true or false, got number"),
            std::string::npos);
  EXPECT_NE(errorOf("directional", R"({"directional_lightmaps": "yes"})")
                .find("directional_lightmaps: expected true or false, got string"),
            std::string::npos);
}

}  // namespace
}  // namespace rad::jobs
