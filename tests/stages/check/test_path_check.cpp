// A process path checked for cellmap_arm on tiny synthetic maps: sampling every step with the
// torch-down orientation or the waypoints' own (slerped), a path through an obstacle colliding
// with the tool, a path out of reach unreachable, and a free path in front of the robot.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "stages/check/path_check.hpp"
#include "stages/robot/robot_yaml.hpp"
#include "tests/stages/robot/robot_fixtures.hpp"

namespace cellmap::check {
namespace {

ProcessPath worldPath(std::initializer_list<Eigen::Vector3d> points) {
  ProcessPath path;
  path.frame = ProcessPath::Frame::World;
  for (const auto& p : points) path.waypoints.push_back(Waypoint{p, std::nullopt, 0.002});
  return path;
}

TEST(PathCheck, AToolOrientationIsAQuaternionOrRollPitchYawInDegrees) {
  const Eigen::Quaterniond down(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(parseToolOrientation({"0", "1", "0", "0"}, {})
                  .toRotationMatrix()
                  .isApprox(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix()));
  EXPECT_TRUE(parseToolOrientation({"2", "0", "0", "0"}, {}).isApprox(down)) << "normalized";
  EXPECT_TRUE(parseToolOrientation({"180", "0", "0"}, {})
                  .toRotationMatrix()
                  .isApprox(down.toRotationMatrix(), 1e-12));
  const Eigen::Quaterniond rpy = parseToolOrientation({"10 deg", "0.2 rad", "30"}, {});
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(M_PI / 18, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  EXPECT_TRUE(rpy.toRotationMatrix().isApprox(R, 1e-12));
  const Location where{{}, std::nullopt, "tool_orientation"};
  for (const std::vector<std::string>& bad :
       std::vector<std::vector<std::string>>{{"0", "0", "0", "0"},
                                             {"0", "1"},
                                             {"0", "1", "0", "x"},
                                             {"nan", "0", "0"},
                                             {"1 mm", "0", "0"}}) {
    try {
      (void)parseToolOrientation(bad, where);
      ADD_FAILURE() << "accepted " << bad.size() << " values";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.where().key, "tool_orientation");
      EXPECT_NE(std::string(e.what()).find("[qx, qy, qz, qw]"), std::string::npos) << e.what();
    }
  }
}

std::unique_ptr<octomap::OcTree> wallMap(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  auto tree = std::make_unique<octomap::OcTree>(0.01);
  for (double x = min.x(); x <= max.x() + 1e-9; x += 0.01)
    for (double y = min.y(); y <= max.y() + 1e-9; y += 0.01)
      for (double z = min.z(); z <= max.z() + 1e-9; z += 0.01)
        tree->updateNode(
            octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
            true);
  tree->updateInnerOccupancy();
  return tree;
}

TEST(PathCheck, PosesEveryStepTorchDownOrSlerpedBetweenGivenOrientations) {
  ProcessPath path = worldPath({{0, 0, 0.4}, {0.1, 0, 0.4}, {0.1, 0.05, 0.4}});
  PathCheckOptions options;
  const auto poses = samplePath(path, options);
  ASSERT_EQ(poses.size(), 101u + 50u);
  EXPECT_EQ(poses.front().first, 0u);
  EXPECT_EQ(poses.back().first, 1u);
  EXPECT_TRUE(poses[50].second.translation().isApprox(Eigen::Vector3d(0.05, 0, 0.4)));
  for (const auto& [segment, T] : poses) {
    EXPECT_TRUE(T.linear().col(2).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
    EXPECT_TRUE(T.linear().col(0).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  }
  // A tilt turns the torch about its x axis; a heading about world z.
  options.tilt_rad = M_PI / 6;
  options.heading_rad = M_PI / 2;
  const Pose tilted = samplePath(path, options).front().second;
  EXPECT_NEAR(tilted.linear().col(2).z(), -std::cos(M_PI / 6), 1e-12);
  EXPECT_TRUE(tilted.linear().col(0).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  // Orientations given at both ends of a segment are slerped.
  path.waypoints[0].orientation = Eigen::Quaterniond::Identity();
  path.waypoints[1].orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const auto given = samplePath(path, PathCheckOptions{});
  EXPECT_NEAR(Eigen::AngleAxisd(given[50].second.linear()).angle(), M_PI / 4, 1e-9);
  path.frame = ProcessPath::Frame::Part;
  EXPECT_THROW((void)samplePath(path, PathCheckOptions{}), ConfigError);
  options.step_m = 0;
  EXPECT_THROW(options.validate(), ConfigError);
  // A configured tool orientation replaces the torch-down default where no waypoint gives one.
  options = PathCheckOptions{};
  options.tool_orientation = parseToolOrientation({"180", "0", "-90 deg"}, {});
  const Pose turned = samplePath(worldPath({{0, 0, 0.4}, {0.1, 0, 0.4}}), options).front().second;
  EXPECT_TRUE(turned.linear().col(2).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE(turned.linear().col(0).isApprox(-Eigen::Vector3d::UnitY(), 1e-12));
}

// In front of cellmap_arm (base at (0, -1.2, 0) facing +y): the edge of case 1 at a working
// height. A wall 5 cm beside it is not touched; a wall across it is hit by the tool.
const Eigen::Vector3d kA(-0.1, -0.2, 0.4), kB(0.2, -0.2, 0.4);

TEST(PathCheck, APathThatWouldMakeTooManyPosesIsRefusedBeforeAnyIsMade) {
  // A 10^6 m segment at 1 mm: 10^9 poses, refused at once naming step and max_poses.
  const ProcessPath path = worldPath({{0, 0, 0.4}, {1e6, 0, 0.4}});
  EXPECT_NEAR(countPathPoses(path, 0.001), 1e9 + 1, 1.0);
  try {
    (void)samplePath(path, PathCheckOptions{});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().key, "step");
    EXPECT_NE(e.message().find("1e+09 tool poses"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("max_poses"), std::string::npos) << e.message();
  }
  PathCheckOptions few;
  few.max_poses = 101;
  EXPECT_EQ(samplePath(worldPath({{0, 0, 0.4}, {0.1, 0, 0.4}}), few).size(), 101u);
  few.max_poses = 100;
  EXPECT_THROW((void)samplePath(worldPath({{0, 0, 0.4}, {0.1, 0, 0.4}}), few), ConfigError);
}

TEST(PathCheck, AFreePathInFrontOfTheRobotIsReachableAndFree) {
  const robot::RobotModel arm = robot::loadRobot(test::cellmapArmYaml());
  const auto map = wallMap({-0.3, 0.0, 0.0}, {0.3, 0.02, 0.5});  // a wall 20 cm behind the path
  const StateChecker checker(arm, *map);
  const PathCheck r = checkPath(checker, worldPath({kA, kB}), PathCheckOptions{});
  EXPECT_EQ(r.poses, 301u);
  EXPECT_EQ(r.unreachable, 0u);
  EXPECT_EQ(r.colliding, 0u);
  EXPECT_EQ(r.self_colliding, 0u);
  EXPECT_EQ(r.jumps, 0u) << "max jump " << r.max_joint_jump_rad;
  EXPECT_TRUE(r.ok());
  ASSERT_TRUE(r.min_clearance_m.has_value());
  EXPECT_GT(*r.min_clearance_m, 0.1);
  EXPECT_LT(*r.min_clearance_m, 0.25);
}

TEST(PathCheck, APathThroughAnObstacleCollidesWithTheTool) {
  const robot::RobotModel arm = robot::loadRobot(test::cellmapArmYaml());
  const auto map = wallMap({0.04, -0.3, 0.3}, {0.06, -0.1, 0.5});  // across the path at x = 5 cm
  const StateChecker checker(arm, *map);
  PathCheckOptions options;
  options.max_examples = 3;
  const PathCheck r = checkPath(checker, worldPath({kA, kB}), options);
  EXPECT_EQ(r.unreachable, 0u);
  EXPECT_GT(r.colliding, 0u);
  EXPECT_LT(r.colliding, r.poses);
  ASSERT_EQ(r.colliding_examples.size(), 3u);
  const PosePoint& first = r.colliding_examples.front();
  EXPECT_EQ(first.state.link, robot::kToolLink);
  // The first colliding pose is where the torch (22 mm body, 13 mm neck) reaches the wall.
  EXPECT_GT(first.T_world_tcp.translation().x(), 0.04 - 0.1);
  EXPECT_LE(first.T_world_tcp.translation().x(), 0.04 + 1e-9);
  EXPECT_FALSE(r.ok());
}

TEST(PathCheck, APathOutOfReachIsUnreachable) {
  const robot::RobotModel arm = robot::loadRobot(test::cellmapArmYaml());
  const auto map = wallMap({3, 3, 3}, {3.02, 3.02, 3.02});
  const StateChecker checker(arm, *map);
  // 2.5 m beyond the base: the KR 16-2's reach is about 1.6 m.
  const PathCheck r =
      checkPath(checker, worldPath({kA, {0.0, 1.3, 0.4}, {0.1, 1.3, 0.4}}), PathCheckOptions{});
  EXPECT_GT(r.unreachable, 100u);
  EXPECT_LT(r.unreachable, r.poses);
  ASSERT_FALSE(r.unreachable_examples.empty());
  EXPECT_FALSE(r.unreachable_examples.front().reachable);
  EXPECT_EQ(r.unreachable_examples.front().segment, 0u);
  EXPECT_FALSE(r.ok());
  PathCheckOptions wrong_home;
  wrong_home.home = robot::JointVector::Zero(3);
  EXPECT_THROW((void)checkPath(checker, worldPath({kA}), wrong_home), ConfigError);
}

}  // namespace
}  // namespace cellmap::check
