#include "tests/test_paths.h"

#include <unistd.h>

#include <string>

namespace rad::test {

std::filesystem::path testData() { return RADIOSITY_TEST_DATA; }
std::filesystem::path sourceDir() { return RADIOSITY_SOURCE_DIR; }
std::filesystem::path cliPath() { return RADIOSITY_CLI; }

std::filesystem::path freshTempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("radiosity-test-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace rad::test
