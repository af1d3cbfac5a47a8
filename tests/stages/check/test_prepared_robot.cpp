// A robot prepared once and placed per state (prepared_robot.hpp) puts every shape exactly where
// RobotModel::worldShapes puts it, tool first; the state check asked for a part of its work
// (Query) computes that part with the same verdict and leaves the rest empty.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <random>

#include "stages/check/prepared_robot.hpp"
#include "stages/check/state_check.hpp"
#include "stages/robot/robot_yaml.hpp"
#include "tests/stages/robot/robot_fixtures.hpp"

namespace cellmap::check {
namespace {

/// Joint vectors uniform within the limits (fixed seed).
std::vector<robot::JointVector> randomStates(const robot::RobotModel& robot, std::size_t n) {
  std::mt19937 rng(20261222);
  std::vector<robot::JointVector> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(test::randomJoints(robot, rng));
  return out;
}

/// A slab of 2 cm voxels through the arm's workspace: some states collide, some do not.
std::unique_ptr<octomap::OcTree> slabMap(const robot::RobotModel& arm) {
  auto tree = std::make_unique<octomap::OcTree>(0.02);
  const Eigen::Vector3d base = arm.T_world_base().translation();
  for (double x = -0.6; x <= 0.6; x += 0.02)
    for (double y = -0.6; y <= 0.6; y += 0.02)
      tree->updateNode(
          octomap::point3d(static_cast<float>(base.x() + x), static_cast<float>(base.y() + y),
                           static_cast<float>(base.z() + 1.2)),
          true);
  tree->updateInnerOccupancy();
  return tree;
}

TEST(PreparedRobot, PlacesEveryShapeWhereWorldShapesPutsItToolFirst) {
  const robot::RobotModel arm = robot::loadRobot(test::cellmapArmYaml());
  const PreparedRobot prepared(arm);
  for (const robot::JointVector& q : randomStates(arm, 20)) {
    std::vector<robot::WorldShape> expected = arm.worldShapes(q);
    std::stable_partition(expected.begin(), expected.end(),
                          [](const robot::WorldShape& s) { return s.link == robot::kToolLink; });
    const std::vector<Pose> poses = prepared.poses(q);
    std::vector<collision::PlacedShape> placed;
    prepared.place(q, placed);
    ASSERT_EQ(poses.size(), expected.size());
    ASSERT_EQ(placed.size(), expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k) {
      EXPECT_EQ(prepared.linkName(k), expected[k].link);
      EXPECT_TRUE(poses[k].matrix() == expected[k].shape.pose.matrix()) << k;
      const collision::PlacedShape once = collision::place(expected[k].shape);
      EXPECT_TRUE(placed[k].aabb_min == once.aabb_min && placed[k].aabb_max == once.aabb_max) << k;
    }
  }
}

TEST(Query, ReadsAllAndCommaLists) {
  const Location where{"--query", std::nullopt, {}};
  EXPECT_EQ(Query::parse("all", where).names(),
            (std::vector<std::string>{"collision", "self", "clearance"}));
  const Query q = Query::parse("collision, self", where);
  EXPECT_EQ(q.names(), (std::vector<std::string>{"collision", "self"}));
  EXPECT_EQ(q.skippedText(), "clearance");
  EXPECT_EQ(Query::parse("clearance", where).skippedText(), "collision, self");
  EXPECT_TRUE(Query::parse("all", where).skippedText().empty());
  EXPECT_THROW((void)Query::parse("collision,", where), ConfigError);
  EXPECT_THROW((void)Query::parse("", where), ConfigError);
  EXPECT_THROW((void)Query::parse("distance", where), ConfigError);
}

TEST(Query, EachPartHasTheVerdictOfAllAndTheRestStaysEmpty) {
  const robot::RobotModel arm = robot::loadRobot(test::cellmapArmYaml());
  const auto map = slabMap(arm);
  const StateChecker all(arm, *map);
  const auto only = [&](const char* text) {
    StateCheckOptions o;
    o.query = Query::parse(text, {});
    return std::make_unique<StateChecker>(arm, *map, o);
  };
  const auto collision = only("collision"), self = only("self"), clearance = only("clearance");
  std::size_t colliding = 0;
  for (const robot::JointVector& q : randomStates(arm, 200)) {
    const StateCheck a = all.check(q);
    const StateCheck c = collision->check(q), s = self->check(q), d = clearance->check(q);
    colliding += a.collides;
    EXPECT_EQ(c.collides, a.collides);
    EXPECT_EQ(c.link, a.link);
    EXPECT_FALSE(c.self_collision.has_value());
    EXPECT_FALSE(c.clearance_m.has_value());
    EXPECT_EQ(c.clearance_shapes, 0u);
    EXPECT_EQ(s.self_collision, a.self_collision);
    EXPECT_FALSE(s.collides);
    EXPECT_FALSE(s.clearance_m.has_value());
    EXPECT_EQ(d.clearance_m, a.clearance_m);
    EXPECT_EQ(d.clearance_link, a.clearance_link);
    EXPECT_FALSE(d.collides);
    EXPECT_FALSE(d.self_collision.has_value());
  }
  EXPECT_GT(colliding, 10u);
  EXPECT_LT(colliding, 190u);
}

}  // namespace
}  // namespace cellmap::check
