// Child processes: the kernel's memory limit on a child (RLIMIT_DATA) holds whatever it asks for.
#include "jobs/process.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <fstream>
#include <sstream>

namespace rad::jobs {
namespace {

namespace fs = std::filesystem;

int exitCodeOf(const std::vector<std::string>& argv, uint64_t data_limit, const fs::path& log) {
  ChildProcess child(argv, fs::temp_directory_path(), log, 0, data_limit);
  const int status = *child.wait(true);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(ChildProcess, TheKernelRefusesMemoryBeyondTheDataLimit) {
  const fs::path dir = test::freshTempDir("process_data_limit");
  // 300 MiB, touched at once: refused under a 128 MiB limit, granted without one.
  const std::vector<std::string> grab{"/usr/bin/python3", "-c", "b = bytearray(300 << 20); print('granted')"};
  EXPECT_NE(exitCodeOf(grab, 128ull << 20, dir / "limited.log"), 0);
  std::ifstream limited(dir / "limited.log");
  std::stringstream text;
  text << limited.rdbuf();
  EXPECT_NE(text.str().find("MemoryError"), std::string::npos) << text.str();
  EXPECT_EQ(exitCodeOf(grab, 0, dir / "free.log"), 0);
}

}  // namespace
}  // namespace rad::jobs
