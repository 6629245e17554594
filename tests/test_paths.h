#pragma once
#include <filesystem>

namespace rad::test {

// ../shared/data next to the checkout.
std::filesystem::path sharedData();
// The repository root.
std::filesystem::path sourceDir();
// The built `radiosity` executable.
std::filesystem::path cliPath();
// A fresh, empty directory under the system temp folder, unique to this test.
std::filesystem::path freshTempDir(const std::string& name);

}  // namespace rad::test
