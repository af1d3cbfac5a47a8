// readPointFile(): the scans render and localize read, through cellmap's own PCD reader.
#include "stages/profiles/point_file.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "pipeline/core/error.hpp"
#include "stages/export/cloud_writer.hpp"
#include "tests/stages/profiles/tiny_dataset.hpp"

namespace cellmap {
namespace {

using test::TempDir;
using test::throwsWith;
using test::writeFile;

TEST(ReadPointFile, ReadsTheCloudThatExportCloudWritesWithItsSensorOrigins) {
  SensorCloud cloud;
  cloud.passes = {"pass_0", "pass_1"};
  for (int k = 0; k < 3; ++k) {
    ProfileInfo info;
    info.pass = k == 2 ? 1 : 0;
    info.index = static_cast<std::uint32_t>(k);
    info.T_world_sensor.translation() = Eigen::Vector3d(0.1 * k, -0.2, 1.5);
    cloud.profiles.push_back(info);
  }
  for (int i = 0; i < 7; ++i) {
    cloud.push(Eigen::Vector3f(0.01f * i, 0.5f, -0.25f * i), static_cast<std::uint32_t>(i % 3));
    cloud.intensity.push_back(static_cast<float>(i));
  }
  TempDir dir;
  writeCloud(cloud, dir / "cloud.pcd");
  const PointFile file = readPointFile(dir / "cloud.pcd");
  ASSERT_EQ(file.points.size(), 7u);
  ASSERT_EQ(file.origins.size(), 7u);
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(file.points[i], cloud.points[i].cast<double>()) << i;
    EXPECT_LT((file.origins[i] - cloud.origin(i)).norm(), 1e-7) << i;
  }
  const PointFile mm = readPointFile(dir / "cloud.pcd", 1e-3);
  EXPECT_DOUBLE_EQ(mm.points[3].z(), -0.75e-3);
  EXPECT_NEAR(mm.origins[2].x(), 0.2e-3, 1e-10);
}

TEST(ReadPointFile, TakesAnyNumericTypeAndDropsNaNPoints) {
  TempDir dir;
  const auto file = writeFile(dir / "mm.pcd",
                              "FIELDS x y z\nSIZE 2 2 4\nTYPE I I F\nWIDTH 3\nHEIGHT 1\nPOINTS 3\n"
                              "DATA ascii\n-12 7 250.5\n0 0 nan\n1 2 3\n");
  const auto points = readPoints(file, 1e-3);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_DOUBLE_EQ(points[0].x(), -0.012);
  EXPECT_DOUBLE_EQ(points[0].z(), 0.2505);
}

TEST(ReadPointFile, RefusesInfiniteCoordinatesCountTwoAndNothingFinite) {
  TempDir dir;
  const std::string h = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n";
  const auto expectBad = [&](const std::string& text, const std::vector<std::string>& what) {
    const auto file = writeFile(dir / "bad.pcd", text);
    std::vector<std::string> parts = what;
    parts.push_back(file.string());
    EXPECT_TRUE(throwsWith<InputError>([&] { (void)readPointFile(file); }, parts)) << text;
  };
  expectBad(h + "DATA ascii\n1 2 3\n1 -inf 3\n", {"point 1 has an infinite coordinate"});
  expectBad(h + "DATA ascii\nnan 2 3\n1 nan 3\n", {"holds no finite point"});
  expectBad(
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 2 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\n"
      "DATA ascii\n1 2 3 4\n",
      {"'y' has COUNT 2"});
  expectBad(
      "FIELDS x y z vp_x vp_y vp_z\nSIZE 4 4 4 4 4 4\nTYPE F F F F F F\nWIDTH 1\nPOINTS 1\n"
      "DATA ascii\n1 2 3 0 nan 0\n",
      {"non-finite sensor origin"});
  expectBad("FIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2\n",
            {"no fields x y z"});
  expectBad("", {"empty file"});
  EXPECT_TRUE(throwsWith<InputError>([&] { (void)readPointFile(dir / "none.pcd"); },
                                     {"none.pcd", "no such file"}));
  EXPECT_TRUE(
      throwsWith<InputError>([&] { (void)readPointFile(dir.path()); }, {"not a regular file"}));
}

}  // namespace
}  // namespace cellmap
