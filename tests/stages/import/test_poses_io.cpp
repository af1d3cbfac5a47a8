#include <gtest/gtest.h>

#include "stages/import/poses_io.hpp"
#include "tests/stages/import/import_test_support.hpp"

namespace cellmap::import {
namespace {

using test::errorOf;
using test::TempDir;
using test::writeFile;

const Eigen::Matrix3d kRz90 =
    Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();

TEST(RotationZYX, IsRzRyRxInDegrees) {
  const Eigen::Matrix3d R = rotationZYX(30, -20, 10);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(-20 * M_PI / 180, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  EXPECT_LT((R - expected).norm(), 1e-12);
  // Rz(90) turns x into y.
  EXPECT_LT((rotationZYX(90, 0, 0) * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(),
            1e-12);
}

TEST(PoseLog, TheFourLayoutsGiveTheSamePose) {
  TempDir dir;
  const std::vector<std::pair<PoseFormat, std::string>> logs = {
      {PoseFormat::Tum,
       "# t x y z qx qy qz qw\n1.0 0.1 0.2 0.3 0 0 0.7071067811865476 0.7071067811865476\n"},
      {PoseFormat::Kuka, "time,X,Y,Z,A,B,C\n1.0,100,200,300,90,0,0\n"},
      {PoseFormat::Abb, "1.0 100 200 300 0.7071067811865476 0 0 0.7071067811865476\n"},
      {PoseFormat::Xyzwpr, "1.0\t100\t200\t300\t0\t0\t90\n"},
  };
  for (const auto& [format, text] : logs) {
    const auto poses = readPoseLog(writeFile(dir / "log.txt", text), format);
    ASSERT_EQ(poses.size(), 1u);
    EXPECT_DOUBLE_EQ(poses[0].t, 1.0);
    EXPECT_LT((poses[0].T.translation() - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 1e-12);
    EXPECT_LT((poses[0].T.linear() - kRz90).norm(), 1e-9) << static_cast<int>(format);
  }
}

TEST(PoseLog, KukaAnglesAreABCAboutZYX) {
  TempDir dir;
  const auto poses =
      readPoseLog(writeFile(dir / "kuka.csv", "0 0 0 0 10 20 30\n"), PoseFormat::Kuka);
  EXPECT_LT((poses[0].T.linear() - rotationZYX(10, 20, 30)).norm(), 1e-12);
  const auto wpr =
      readPoseLog(writeFile(dir / "wpr.txt", "0 0 0 0 10 20 30\n"), PoseFormat::Xyzwpr);
  EXPECT_LT((wpr[0].T.linear() - rotationZYX(30, 20, 10)).norm(), 1e-12);
}

TEST(PoseLog, ErrorsNameFileAndLine) {
  TempDir dir;
  const auto bad = writeFile(dir / "bad.tum", "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0\n");
  const std::string short_row = errorOf([&] { (void)readPoseLog(bad, PoseFormat::Tum); });
  EXPECT_NE(short_row.find("bad.tum:2"), std::string::npos) << short_row;
  EXPECT_NE(short_row.find("expected 8 values"), std::string::npos) << short_row;
  const auto back = writeFile(dir / "back.tum", "1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  const std::string stamps = errorOf([&] { (void)readPoseLog(back, PoseFormat::Tum); });
  EXPECT_NE(stamps.find("back.tum:2"), std::string::npos) << stamps;
  EXPECT_NE(stamps.find("increase strictly"), std::string::npos) << stamps;
  const auto word = writeFile(dir / "word.txt", "0 1 2 3 4 5 x\n");
  const std::string number = errorOf([&] { (void)readPoseLog(word, PoseFormat::Kuka); });
  EXPECT_NE(number.find("word.txt:1"), std::string::npos) << number;
  EXPECT_NE(number.find("column 7"), std::string::npos) << number;
}

TEST(PoseList, RobCalibratorJsonAndTextLines) {
  TempDir dir;
  const auto json = writeFile(dir / "RobPoses.rob",
                              R"({"RobPoses": [[100, 0, 0, 0, 0, 90], [0, 50, 0, 90, 0, 0]]})");
  const auto poses = readPoseList(json);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_LT((poses[0].translation() - Eigen::Vector3d(0.1, 0, 0)).norm(), 1e-12);
  EXPECT_LT((poses[0].linear() - kRz90).norm(), 1e-12);
  EXPECT_LT((poses[1].linear() - rotationZYX(0, 0, 90)).norm(), 1e-12);
  const auto text = readPoseList(writeFile(dir / "robpose.txt", "100 0 0 0 0 90\n0 50 0 90 0 0\n"));
  ASSERT_EQ(text.size(), 2u);
  EXPECT_TRUE(cellmap::test::poseNear(text[1], poses[1], 1e-12, 1e-12));

  const auto broken = writeFile(dir / "broken.rob", R"({"RobPoses": [[1, 2, 3, 4, 5]]})");
  const std::string e = errorOf([&] { (void)readPoseList(broken); });
  EXPECT_NE(e.find("RobPoses[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 6 numbers"), std::string::npos) << e;
}

TEST(HandEye, YamlInMmAndRobCalibratorMatrix) {
  TempDir dir;
  const auto yaml = writeFile(dir / "he.yaml",
                              "units: mm\nT_flange_sensor: {position: [10, 20, 30], orientation: "
                              "[0, 0, 0.7071067811865476, 0.7071067811865476]}\n");
  const Pose a = readHandEye(yaml);
  EXPECT_LT((a.translation() - Eigen::Vector3d(0.01, 0.02, 0.03)).norm(), 1e-12);
  EXPECT_LT((a.linear() - kRz90).norm(), 1e-9);
  const auto sec = writeFile(dir / "calibration.sec",
                             R"({"Solution": {"HTM": [[0, -1, 0, 10], [1, 0, 0, 20], [0, 0, 1, 30],
                                 [0, 0, 0, 1]]}})");
  EXPECT_TRUE(cellmap::test::poseNear(readHandEye(sec), a, 1e-12, 1e-9));
  const auto skew = writeFile(dir / "skew.sec",
                              R"({"Solution": {"HTM": [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0],
                                  [0, 0, 0, 1]]}})");
  const std::string e = errorOf([&] { (void)readHandEye(skew); });
  EXPECT_NE(e.find("Solution.HTM"), std::string::npos) << e;
  EXPECT_NE(e.find("not a rigid transform"), std::string::npos) << e;
}

}  // namespace
}  // namespace cellmap::import
