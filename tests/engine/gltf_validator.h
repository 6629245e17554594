#pragma once
// The Khronos glTF-Validator run from tests (tests/tools/validate_gltf.mjs under node).
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

namespace rad::test {

namespace fs = std::filesystem;

// NODE_PATH for gltf-validator: tests/tools/node_modules (npm install there) first, then
// the machine-wide copy. Empty optional when neither exists.
inline std::optional<std::string> validatorNodePath() {
  const fs::path local = sourceDir() / "tests/tools/node_modules";
  if (fs::exists(local / "gltf-validator/package.json")) return local.string();
  const fs::path system = "/opt/gltfv/node_modules";
  if (fs::exists(system / "gltf-validator/package.json")) return system.string();
  return std::nullopt;
}

inline bool onCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

// Runs tests/tools/validate_gltf.mjs; returns the report (numErrors checked by the caller).
inline nlohmann::json validate(const fs::path& glb) {
  const auto node_path = validatorNodePath();
  if (!node_path) return nullptr;
  const fs::path report = glb.parent_path() / "validation.json";
  const std::string command = "NODE_PATH='" + *node_path + "' node '" +
                              (sourceDir() / "tests/tools/validate_gltf.mjs").string() +
                              "' '" + glb.string() + "' > '" + report.string() + "'";
  const int rc = std::system(command.c_str());
  std::ifstream in(report);
  nlohmann::json json = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (json.is_discarded()) ADD_FAILURE() << "no JSON report from: " << command << " (rc " << rc << ")";
  else if (rc != 0 && json["issues"]["numErrors"] == 0) ADD_FAILURE() << "validator exit " << rc;
  return json;
}

#define REQUIRE_VALIDATOR()                                                                        \
  do {                                                                                             \
    if (!::rad::test::validatorNodePath()) {                                                       \
      if (::rad::test::onCi()) FAIL() << "gltf-validator missing: run npm install in tests/tools"; \
      GTEST_SKIP() << "gltf-validator not installed (npm install in tests/tools)";                 \
    }                                                                                              \
  } while (0)

inline void expectValid(const fs::path& glb) {
  const nlohmann::json report = validate(glb);
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report["issues"]["numErrors"], 0) << report["issues"]["messages"].dump(2);
}

}  // namespace rad::test
