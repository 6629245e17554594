// engine/output/points_csv.cpp: readPointsCsv and writeIlluminanceCsv.
#include "engine/output/points_csv.h"
#include "tests/test_paths.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

namespace rad {
namespace {

namespace fs = std::filesystem;

fs::path writePoints(const std::string& test, const std::string& text) {
  const fs::path path = test::freshTempDir("points_csv_" + test) / "points.csv";
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// The InputError message of reading `text`; fails the test when it reads fine.
std::string errorOf(const std::string& test, const std::string& text) {
  const fs::path path = writePoints(test, text);
  try {
    readPointsCsv(path);
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << "names the file: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
    return message;
  }
  ADD_FAILURE() << "no error for " << text;
  return {};
}

TEST(PointsCsv, ReadsPointsAndNormalisesNormals) {
  const auto points = readPointsCsv(writePoints("good", "x,y,z,nx,ny,nz\n"
                                                        "0.278,0.001,0.28,0,1,0\n"
                                                        "1,2,3,0,0,-2\n"));
  ASSERT_EQ(points.size(), 2u);
  EXPECT_DOUBLE_EQ(points[0].position.x, 0.278);
  EXPECT_DOUBLE_EQ(points[0].position.y, 0.001);
  EXPECT_DOUBLE_EQ(points[0].position.z, 0.28);
  EXPECT_DOUBLE_EQ(points[0].normal.y, 1.0);
  EXPECT_DOUBLE_EQ(points[1].normal.z, -1.0) << "normalised";
  EXPECT_DOUBLE_EQ(glm::length(points[1].normal), 1.0);
}

TEST(PointsCsv, ToleratesWhitespaceCrlfAndBlankLines) {
  const auto points = readPointsCsv(
      writePoints("whitespace", " x , y ,z,nx,ny, nz \r\n 1 , 2 ,3 ,0,1,0\r\n\r\n4,5,6,1,0,0\r\n"));
  ASSERT_EQ(points.size(), 2u);
  EXPECT_DOUBLE_EQ(points[0].position.y, 2.0);
  EXPECT_DOUBLE_EQ(points[1].normal.x, 1.0);
}

TEST(PointsCsv, BadHeaderIsRefused) {
  const std::string message = errorOf("bad_header", "x,y,z,lux\n1,2,3,4\n");
  EXPECT_NE(message.find(":1: expected the header x,y,z,nx,ny,nz"), std::string::npos) << message;
  errorOf("no_header", "1,2,3,0,1,0\n");
  errorOf("empty", "");
}

TEST(PointsCsv, NanIsRefusedWithItsLine) {
  const std::string message = errorOf("nan", "x,y,z,nx,ny,nz\n0,0,0,0,1,0\n0,nan,0,0,1,0\n");
  EXPECT_NE(message.find(":3: y: 'nan' is not finite"), std::string::npos) << message;
}

TEST(PointsCsv, TextIsNotANumber) {
  const std::string message = errorOf("text", "x,y,z,nx,ny,nz\n0,0,0.5m,0,1,0\n");
  EXPECT_NE(message.find(":2: z: '0.5m' is not a number"), std::string::npos) << message;
}

TEST(PointsCsv, ShortRowIsRefused) {
  const std::string message = errorOf("short", "x,y,z,nx,ny,nz\n1,2,3,0,1\n");
  EXPECT_NE(message.find(":2: expected 6 values"), std::string::npos) << message;
  const std::string empty_field = errorOf("empty_field", "x,y,z,nx,ny,nz\n1,,3,0,1,0\n");
  EXPECT_NE(empty_field.find(":2: y: missing value"), std::string::npos) << empty_field;
}

TEST(PointsCsv, ZeroNormalIsRefused) {
  const std::string message = errorOf("zero_normal", "x,y,z,nx,ny,nz\n1,2,3,0,0,0\n");
  EXPECT_NE(message.find(":2: the normal (nx,ny,nz) is zero"), std::string::npos) << message;
}

TEST(PointsCsv, MissingFileIsAnInputError) {
  EXPECT_THROW(readPointsCsv(test::freshTempDir("points_csv_missing") / "none.csv"), InputError);
}

TEST(IlluminanceCsv, WritesHeaderAndRowsThatReadBack) {
  const std::vector<IlluminancePoint> points{{Vec3{0.278, 0.001, 0.28}, Vec3{0.0, 1.0, 0.0}},
                                             {Vec3{-1.5, 2.25, 1e-7}, Vec3{1.0, 0.0, 0.0}}};
  std::ostringstream out;
  writeIlluminanceCsv(out, points, {123.456789, 0.0});
  EXPECT_EQ(out.str(),
            "x,y,z,nx,ny,nz,lux\n"
            "0.278,0.001,0.28,0,1,0,123.457\n"
            "-1.5,2.25,1e-07,1,0,0,0\n");
}

TEST(IlluminanceCsv, RefusesMismatchedCounts) {
  std::ostringstream out;
  EXPECT_THROW(writeIlluminanceCsv(out, {IlluminancePoint{}}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace rad
