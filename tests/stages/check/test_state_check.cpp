// One robot state against a tiny synthetic map: a cube of occupied voxels put where one link of
// cellmap_arm is, so the check must name that link and that voxel; the same map with the arm
// turned away is free with a clearance; self-collision and bad joint counts.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "stages/check/state_check.hpp"
#include "stages/collision/octree_collider.hpp"
#include "stages/multimap/area.hpp"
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
  // The clearance covers every shape (boxes and prisms too): the nearest of them, each as the
  // collider measures it; no farther than the nearest sphere or capsule (their exact distance).
  const auto shapes = arm.worldShapes(away);
  EXPECT_EQ(r.clearance_shapes, shapes.size());
  ASSERT_TRUE(r.clearance_m.has_value());
  const collision::OctreeCollider collider(*map);
  double nearest = std::numeric_limits<double>::infinity(), nearest_round = nearest;
  std::string nearest_link;
  for (const auto& s : shapes) {
    const double d = collider.clearance(s.shape).distance_m;
    if (d < nearest) {
      nearest = d;
      nearest_link = s.link;
    }
    const collision::PlacedShape p = collision::place(s.shape);
    if (p.kind == collision::PlacedShape::Kind::Segment) {
      const double h = 0.005;
      nearest_round = std::min(nearest_round, std::sqrt(multimap::segmentBoxDistanceSquared(
                                                  p.a, p.b, at.array() - h, at.array() + h)) -
                                                  p.radius_m);
    }
  }
  EXPECT_NEAR(*r.clearance_m, nearest, 1e-12);
  EXPECT_EQ(r.clearance_link, nearest_link);
  EXPECT_LE(*r.clearance_m, nearest_round + 1e-9);
  // Turned by 180 deg about the base, the torch is about twice its distance to the base axis
  // away from the cube, minus the torch's and the cube's extent: the arm is nearer.
  const Eigen::Vector3d axis = arm.T_world_base().translation();
  const double radial = Eigen::Vector2d(at.x() - axis.x(), at.y() - axis.y()).norm();
  EXPECT_GT(nearest_round, 2.0 * radial - 0.5);
  EXPECT_GT(*r.clearance_m, 0.1);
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
