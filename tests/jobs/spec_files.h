#pragma once
// Job spec files written for a test, and the one-line error of reading one.
#include "engine/core/types.h"
#include "jobs/job_spec.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace rad::test {

// `text` as DIR/job.json in a fresh folder named after `test`.
inline std::filesystem::path writeSpec(const std::string& test, const std::string& text) {
  const std::filesystem::path path = freshTempDir("spec_" + test) / "job.json";
  std::ofstream(path) << text;
  return path;
}

// The InputError message of reading `text` as a spec (checked to name the file and to be one
// line); fails the test when it reads fine.
inline std::string specErrorOf(const std::string& test, const std::string& text) {
  const std::filesystem::path path = writeSpec(test, text);
  try {
    jobs::readJobSpecFile(path);
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path.string() + ": "), std::string::npos) << "names the file: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
    return message;
  }
  ADD_FAILURE() << "no error for " << text;
  return {};
}

}  // namespace rad::test
