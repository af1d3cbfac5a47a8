// The shipped robot in the shipped cell: cellmap_arm with its torch reaches every waypoint of
// box_on_pallet's process path (as the cell layout places the box, and as it truly stands) with
// the torch pointing down (any heading, tilted +-20 deg), without colliding with itself.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "pipeline/process_path_io.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/robot/robot_yaml.hpp"
#include "stages/robot/self_collision.hpp"
#include "tests/stages/robot/robot_fixtures.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::robot {
namespace {

namespace fs = std::filesystem;

const fs::path kCell = test::sourceDir() / "datasets/box_on_pallet";

std::vector<Eigen::Vector3d> worldWaypoints(const std::string& pose_file) {
  const Pose T_world_part = YamlNode::loadFile(kCell / pose_file)["T_world_part"].asPose();
  const ProcessPath path = readProcessPath(kCell / "process_path.yaml").transformed(T_world_part);
  std::vector<Eigen::Vector3d> out;
  for (const auto& w : path.waypoints) out.push_back(w.position);
  return out;
}

/// The torch's axis (TCP z) straight down, turned by `yaw` about the vertical and tilted by
/// `tilt` about the TCP's x.
Pose torchDown(const Eigen::Vector3d& at, double yaw, double tilt) {
  Pose T = Pose::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = at;
  return T;
}

class CellmapArmInBoxOnPallet : public ::testing::TestWithParam<std::string> {};

TEST_P(CellmapArmInBoxOnPallet, EveryWaypointIsReachableTorchDownWithoutSelfCollision) {
  const RobotModel arm = loadRobot(test::cellmapArmYaml());
  const SelfCollisionChecker checker(arm);
  // The foot (0.5 m square) stands on the floor beside the EUR pallet (x +-0.6 m, y +-0.4 m).
  const Eigen::Vector3d base = arm.T_world_base().translation();
  EXPECT_NEAR(base.z(), 0.0, 1e-12);
  EXPECT_LT(base.y() + 0.25, -0.4);
  const auto waypoints = worldWaypoints(GetParam());
  ASSERT_EQ(waypoints.size(), 4u);
  std::size_t targets = 0, all_solutions = 0, all_free = 0;
  for (std::size_t i = 0; i < waypoints.size(); ++i)
    for (const double yaw_deg : {0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0})
      for (const double tilt_deg : {0.0, 20.0, -20.0}) {
        const Pose target =
            torchDown(waypoints[i], yaw_deg * M_PI / 180.0, tilt_deg * M_PI / 180.0);
        const auto solutions = arm.inverse(target);
        int free = 0;
        for (const auto& q : solutions) {
          EXPECT_TRUE(test::poseNear(arm.T_world_tcp(q), target, 1e-9, 1e-9));
          free += !checker.check(q, true).collides();
        }
        ++targets;
        all_solutions += solutions.size();
        all_free += free;
        EXPECT_GT(free, 0) << "waypoint " << i << " at " << waypoints[i].transpose() << ", yaw "
                           << yaw_deg << " deg, tilt " << tilt_deg << " deg: " << solutions.size()
                           << " solutions, none free of self-collision";
      }
  std::cout << GetParam() << ": " << targets << " torch poses at the 4 waypoints, " << all_solutions
            << " IK solutions, " << all_free << " of them self-collision free\n";
}

INSTANTIATE_TEST_SUITE_P(Poses, CellmapArmInBoxOnPallet,
                         ::testing::Values("part/nominal_pose.yaml", "ground_truth.yaml"),
                         [](const auto& info) {
                           return std::string(info.param == "ground_truth.yaml" ? "TruePose"
                                                                                : "NominalPose");
                         });

}  // namespace
}  // namespace cellmap::robot
