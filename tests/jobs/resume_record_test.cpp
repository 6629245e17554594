// The resume record: what `radiosity resume DIR` and `bake --resume` read back.
#include "jobs/resume_record.h"

#include "engine/core/types.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace rad::jobs {
namespace {

namespace fs = std::filesystem;

class ResumeRecordTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::freshTempDir("resume-record");
    previous_ = fs::current_path();
    fs::current_path(dir_);
    scene_ = dir_ / "scene.gltf";
    std::ofstream(scene_) << "{\"asset\": {\"version\": \"2.0\"}}";
  }
  void TearDown() override {
    fs::current_path(previous_);
    fs::remove_all(dir_);
  }
  fs::path dir_, previous_, scene_;
  const std::vector<std::string> args_{"bake", "scene.gltf", "--out", "out", "--basis", "linear"};
};

TEST_F(ResumeRecordTest, NamesExactlyTheCommandAndTheSceneItWasWrittenFor) {
  writeResumeRecord(dir_ / "out", scene_, args_);
  EXPECT_TRUE(fs::exists(dir_ / "out" / kResumeFile));
  EXPECT_FALSE(fs::exists(dir_ / "out" / (std::string(kResumeFile) + ".tmp")));
  EXPECT_TRUE(sameBakeRecorded(dir_ / "out", args_, scene_));
  std::vector<std::string> other = args_;
  other.back() = "quadratic";
  EXPECT_FALSE(sameBakeRecorded(dir_ / "out", other, scene_));
  // The same size, other bytes: the checksum tells them apart.
  std::ofstream(scene_) << "{\"asset\": {\"version\": \"2.1\"}}";
  EXPECT_FALSE(sameBakeRecorded(dir_ / "out", args_, scene_));
  EXPECT_FALSE(sameBakeRecorded(dir_ / "elsewhere", args_, scene_));
}

TEST_F(ResumeRecordTest, EnterReturnsToTheBakesFolderAndChecksTheScene) {
  writeResumeRecord(dir_ / "out", scene_, args_);
  fs::current_path(fs::temp_directory_path());
  const ResumeRecord record = ResumeRecord::enter(dir_ / "out");
  EXPECT_EQ(fs::current_path(), dir_);
  EXPECT_EQ(record.args(), args_);
  EXPECT_NO_THROW(record.checkSceneUnchanged(scene_));
  std::ofstream(scene_, std::ios::app) << " ";
  EXPECT_THROW(record.checkSceneUnchanged(scene_), InputError);
}

TEST_F(ResumeRecordTest, EnterRefusesAFolderWithoutARecordOrWithAForeignOne) {
  try {
    ResumeRecord::enter(dir_);
    FAIL() << "a folder without resume.json was entered";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not the folder of a bake"), std::string::npos) << e.what();
  }
  std::ofstream(dir_ / kResumeFile) << "{\"version\": 2, \"args\": []}";
  EXPECT_THROW(ResumeRecord::enter(dir_), InputError);
  std::ofstream(dir_ / kResumeFile) << "not json";
  EXPECT_THROW(ResumeRecord::enter(dir_), InputError);
}

}  // namespace
}  // namespace rad::jobs
