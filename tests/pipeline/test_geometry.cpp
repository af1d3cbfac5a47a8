#include <gtest/gtest.h>

#include "pipeline/core/error.hpp"
#include "pipeline/core/geometry.hpp"
#include "pipeline/core/units.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

Pose analytic(double t) {
  // Constant velocity along a line and constant rate about a fixed axis.
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(0.1, 0.2, 0.3) + t * Eigen::Vector3d(0.5, -0.25, 0.05);
  T.linear() = Eigen::AngleAxisd(0.8 * t, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return T;
}

TEST(Trajectory, InterpolatesAnalyticMotionExactly) {
  std::vector<StampedPose> log;
  for (int i = 0; i <= 100; ++i) log.push_back({i * 0.004, analytic(i * 0.004)});  // 250 Hz
  const Trajectory traj(log);
  for (int k = 0; k < 200; ++k) {
    const double t = 0.0007 + k * 0.002;  // 500 Hz, other phase
    EXPECT_TRUE(test::poseNear(traj.at(t), analytic(t), 1e-12, 1e-9)) << "t=" << t;
  }
}

TEST(Trajectory, NeverExtrapolates) {
  const Trajectory traj({{1.0, analytic(0)}, {2.0, analytic(1)}});
  EXPECT_NO_THROW((void)traj.at(1.0));
  EXPECT_NO_THROW((void)traj.at(2.0));
  EXPECT_THROW((void)traj.at(0.999), Error);
  EXPECT_THROW((void)traj.at(2.001), Error);
}

TEST(Trajectory, RejectsUnorderedStamps) {
  EXPECT_THROW(Trajectory({{1.0, analytic(0)}, {1.0, analytic(1)}}), Error);
  EXPECT_THROW(Trajectory(std::vector<StampedPose>{}), Error);
}

TEST(Pose, NormalizesQuaternionsAndRejectsBadOnes) {
  const Pose T = makePose({1, 2, 3}, {0, 0, 2, 0});  // 180 deg about z, not normalized
  EXPECT_NEAR((T.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d(-1, 0, 0)).norm(), 0, 1e-12);
  EXPECT_THROW((void)makePose({0, 0, 0}, {0, 0, 0, 0}), Error);
  EXPECT_THROW((void)makePose({0, std::nan(""), 0}, {0, 0, 0, 1}), Error);
  const auto q = quaternionXYZW(T);
  EXPECT_NEAR(q[2], 1.0, 1e-12);
}

TEST(Units, ParsesLengthsAnglesAndRejectsTheRest) {
  EXPECT_DOUBLE_EQ(*parseQuantity("3.2 mm", Quantity::Length), 0.0032);
  EXPECT_DOUBLE_EQ(*parseQuantity("3.2mm", Quantity::Length), 0.0032);
  EXPECT_DOUBLE_EQ(*parseQuantity("0.5", Quantity::Length), 0.5);
  EXPECT_DOUBLE_EQ(*parseQuantity("7", Quantity::Length, "mm"), 0.007);
  EXPECT_NEAR(*parseQuantity("90 deg", Quantity::Angle), M_PI / 2, 1e-15);
  EXPECT_FALSE(parseQuantity("3 deg", Quantity::Length));
  EXPECT_FALSE(parseQuantity("mm", Quantity::Length));
  EXPECT_FALSE(parseQuantity("nan", Quantity::Length));
  EXPECT_FALSE(parseQuantity("1 mm x", Quantity::Length));
}

TEST(ErrorMessage, NamesKeyFileAndLine) {
  const Error e("must be > 0, got -1",
                Location{"config/default.yaml", 21, "stages[3] (filter.voxel_grid).leaf_size"});
  EXPECT_STREQ(
      e.what(),
      "stages[3] (filter.voxel_grid).leaf_size: must be > 0, got -1 (config/default.yaml:21)");
}

}  // namespace
}  // namespace cellmap
