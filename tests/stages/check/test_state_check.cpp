// One robot state against a tiny synthetic map: a cube of occupied voxels put where one link of
// cellmap_arm is, so the check must name that link and that voxel; the same map with the arm
// turned away is free with a clearance; self-collision and bad joint counts.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>

#include "stages/check/state_check.hpp"
#include "stages/collision/octree_collider.hpp"
#include "stages/robot/robot_yaml.hpp"
#include "tests/stages/robot/robot_fixtures.hpp"

namespace cellmap::check {
namespace {

constexpr double kRes = 0.01;

/// An OctoMap at 1 cm with the voxels of a cube of half-edge `half` about `centre` occupied.
std::unique_ptr<octomap::OcTree> cubeMap(const Eigen::Vector3d& centre, double half) {
  auto tree = std::make_unique<octomap::OcTree>(kRes);
  for (double x = -half; x <= half + 1e-9; x += kRes)
    for (double y = -half; y <= half + 1e-9; y += kRes)
      for (double z = -half; z <= half + 1e-9; z += kRes)
        tree->updateNode(
            octomap::point3d(static_cast<float>(centre.x() + x), static_cast<float>(centre.y() + y),
                             static_cast<float>(centre.z() + z)),
            true);
  tree->updateInnerOccupancy();
  return tree;
}

/// The centre of the first shape of `link` at q.
Eigen::Vector3d shapeCentre(const robot::RobotModel& arm, const robot::JointVector& q,
                            const std::string& link) {
  for (const auto& s : arm.worldShapes(q))
    if (s.link == link) return s.shape.pose.translation();
  ADD_FAILURE() << "no shape of " << link;
  return Eigen::Vector3d::Zero();
}

robot::JointVector degrees(std::initializer_list<double> values) {
  robot::JointVector q(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (const double v : values) q[i++] = v * M_PI / 180.0;
  return q;
}

const robot::JointVector kReady = degrees({0, 0, 0, 0, 45, 0});

TEST(StateCheck, AnObstacleAtALinkIsReportedWithThatLinkAndVoxel) {
  const robot::RobotModel arm = robot::loadRobot(test::cellmapArmYaml());
  for (const std::string& link : std::vector<std::string>{"link_3", "link_4", robot::kToolLink}) {
    const Eigen::Vector3d at = shapeCentre(arm, kReady, link);
    const auto map = cubeMap(at, 0.01);
    StateCheckOptions options;
    options.fcl_cross_check = true;
    const StateChecker checker(arm, *map, options);
    const StateCheck r = checker.check(kReady);
    EXPECT_TRUE(r.collides) << link;
    EXPECT_FALSE(r.free());
    EXPECT_EQ(r.link, link) << "obstacle at " << at.transpose();
    EXPECT_LE((r.voxel.center - at).cwiseAbs().maxCoeff(), 0.02 + r.voxel.size_m) << link;
    EXPECT_GT(r.voxel.size_m, 0.0);
    ASSERT_TRUE(r.fcl_collides.has_value());
    EXPECT_TRUE(*r.fcl_collides) << "FCL disagrees for " << link;
    EXPECT_FALSE(r.self_collision.has_value());
  }
}

TEST(StateCheck, TheArmTurnedAwayIsFreeWithTheTorchsClearance) {
  const robot::RobotModel arm = robot::loadRobot(test::cellmapArmYaml());
  const Eigen::Vector3d at = shapeCentre(arm, kReady, robot::kToolLink);
  const auto map = cubeMap(at, 0.01);
  StateCheckOptions options;
  options.max_clearance_m = 5.0;
  options.fcl_cross_check = true;
  const StateChecker checker(arm, *map, options);
  const robot::JointVector away = degrees({180, 0, 0, 0, 45, 0});
  const StateCheck r = checker.check(away);
  EXPECT_TRUE(r.free());
  EXPECT_FALSE(r.collides);
  EXPECT_TRUE(r.link.empty());
  ASSERT_TRUE(r.fcl_collides.has_value());
  EXPECT_FALSE(*r.fcl_collides);
  // The clearance covers the spheres and capsules: on cellmap_arm the torch's body and neck and
  // whatever of the arm the URDF gives as one.
  std::size_t round = 0;
  std::vector<std::string> round_links;
  for (const auto& s : arm.worldShapes(away))
    if (std::holds_alternative<collision::Sphere>(s.shape.geometry) ||
        std::holds_alternative<collision::Capsule>(s.shape.geometry)) {
      ++round;
      round_links.push_back(s.link);
    }
  EXPECT_GE(round, 2u);
  EXPECT_EQ(r.clearance_shapes, round);
  ASSERT_TRUE(r.clearance_m.has_value());
  EXPECT_NE(std::find(round_links.begin(), round_links.end(), r.clearance_link), round_links.end());
  // Turned by 180 deg about the base, the torch is about twice its distance to the base axis
  // away from the cube, minus the torch's and the cube's extent.
  const Eigen::Vector3d axis = arm.T_world_base().translation();
  const double radial = Eigen::Vector2d(at.x() - axis.x(), at.y() - axis.y()).norm();
  EXPECT_GT(*r.clearance_m, 2.0 * radial - 0.5);
  EXPECT_LT(*r.clearance_m, 2.0 * radial + 0.05);
  // With a smaller limit the same obstacle is out of range: no clearance, still free.
  StateCheckOptions near;
  near.max_clearance_m = 0.1;
  const StateChecker short_range(arm, *map, near);
  EXPECT_FALSE(short_range.check(away).clearance_m.has_value());
}

TEST(StateCheck, SelfCollisionAndLimitsAreReported) {
  const robot::RobotModel arm = robot::loadRobot(test::cellmapArmYaml());
  const auto map = cubeMap(Eigen::Vector3d(3, 3, 3), 0.01);
  const StateChecker checker(arm, *map);
  const StateCheck folded = checker.check(degrees({0, 97.4, 45.8, 0, 0, 0}));
  ASSERT_TRUE(folded.self_collision.has_value());
  EXPECT_FALSE(folded.free());
  EXPECT_FALSE(folded.collides);
  const StateCheck beyond = checker.check(degrees({0, 0, 0, 0, 170, 0}));
  EXPECT_FALSE(beyond.within_limits);
  EXPECT_FALSE(beyond.free());
  EXPECT_THROW((void)checker.check(degrees({0, 0, 0})), Error);
}

TEST(StateCheck, JointValuesParseInDegreesOrWithAUnit) {
  const Location at{"--joints", std::nullopt, {}};
  const robot::JointVector q = parseJointVector({"90", "-45 deg", "1.5 rad", "0"}, at);
  ASSERT_EQ(q.size(), 4);
  EXPECT_NEAR(q[0], M_PI / 2, 1e-12);
  EXPECT_NEAR(q[1], -M_PI / 4, 1e-12);
  EXPECT_NEAR(q[2], 1.5, 1e-12);
  EXPECT_THROW((void)parseJointVector({"10", "ten"}, at), ConfigError);
}

}  // namespace
}  // namespace cellmap::check
