#pragma once
#include <filesystem>

namespace rad::test {

// tests/data: the real inputs and references the tests read, with their provenance.
std::filesystem::path testData();
// The repository root.
std::filesystem::path sourceDir();
// The built `radiosity` executable.
std::filesystem::path cliPath();
// A fresh, empty directory under the system temp folder, unique to this test.
std::filesystem::path freshTempDir(const std::string& name);

}  // namespace rad::test
