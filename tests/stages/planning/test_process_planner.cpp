// Planning cellmap_arm along box_on_pallet's test case 1 on a small map made here (the box's walls
// and floor and the pallet deck, 1 cm voxels, at the box's true pose) and on its Multimap: every
// state of the returned path, densified to 1 mm of robot motion, is free on the full map.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pipeline/process_path_io.hpp"
#include "stages/multimap/multimap.hpp"
#include "stages/planning/process_planner.hpp"
#include "stages/robot/robot_yaml.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::planning {
namespace {

const std::filesystem::path kSource = test::sourceDir();

/// Marks every 1 cm voxel of the box [lo, hi] (part frame) moved into the world occupied (or
/// free: scanned space above the box).
void fill(octomap::OcTree& tree, const Pose& T_world_part, const Eigen::Vector3d& lo,
          const Eigen::Vector3d& hi, bool occupied = true) {
  const double step = occupied ? 0.004 : 0.01;
  for (double x = lo.x(); x <= hi.x(); x += step)
    for (double y = lo.y(); y <= hi.y(); y += step)
      for (double z = lo.z(); z <= hi.z(); z += step) {
        const Eigen::Vector3d p = T_world_part * Eigen::Vector3d(x, y, z);
        tree.updateNode(octomap::point3d(p.x(), p.y(), p.z()), occupied, true);
      }
}

/// The open box (400 x 300 x 250 mm, 10 mm walls) on the pallet's deck, as ground_truth.yaml
/// places it (8 deg about z, its floor's centre at (0.04, -0.03, 0.144)).
std::unique_ptr<octomap::OcTree> boxMap() {
  auto tree = std::make_unique<octomap::OcTree>(0.01);
  Pose T_world_part = Pose::Identity();
  T_world_part.linear() = Eigen::AngleAxisd(8.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).matrix();
  T_world_part.translation() = Eigen::Vector3d(0.04, -0.03, 0.144);
  fill(*tree, T_world_part, {-0.2, -0.15, 0.0}, {0.2, 0.15, 0.01});
  fill(*tree, T_world_part, {-0.2, -0.15, 0.0}, {0.2, -0.14, 0.25});
  fill(*tree, T_world_part, {-0.2, 0.14, 0.0}, {0.2, 0.15, 0.25});
  fill(*tree, T_world_part, {-0.2, -0.15, 0.0}, {-0.19, 0.15, 0.25});
  fill(*tree, T_world_part, {0.19, -0.15, 0.0}, {0.2, 0.15, 0.25});
  fill(*tree, Pose::Identity(), {-0.6, -0.4, 0.125}, {0.6, 0.4, 0.14});
  fill(*tree, T_world_part, {-0.25, -0.25, 0.27}, {0.25, 0.2, 0.4}, false);
  tree->updateInnerOccupancy();
  return tree;
}

class ProcessPlanner : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    arm_ =
        new robot::RobotModel(robot::loadRobot(kSource / "datasets/robots/cellmap_arm/robot.yaml"));
    map_ = boxMap().release();
  }
  static void TearDownTestSuite() {
    delete arm_;
    delete map_;
  }
  // robot.yaml's home: (0, 0, 0, 0, 90 deg, 0), the torch down above the pallet.
  static Joints home() { return arm_->home().value(); }
  static inline robot::RobotModel* arm_ = nullptr;
  static inline octomap::OcTree* map_ = nullptr;
};

TEST_F(ProcessPlanner, Case1OnTheMultimapIsFreeOnTheFullMapAndFollowsThePath) {
  const ProcessPath path =
      readProcessPath(kSource / "datasets/box_on_pallet/paths/case1_edge_world.yaml");
  multimap::MultimapConfig config;  // the paper's Multimap 1
  const multimap::Multimap multimap = multimap::build(*map_, path, config);
  ASSERT_LT(multimap.tree->size(), map_->size() / 4);

  ProcessPlanOptions options;
  options.headings_rad =
      rankHeadings(*arm_, path, home(), options.sample_step_m, {0.0, M_PI / 2, M_PI, 1.5 * M_PI});
  ASSERT_FALSE(options.headings_rad.empty());
  const RobotStateChecker on_multimap(*arm_, *multimap.tree);
  const ProcessPlan plan = planProcessPath(*arm_, on_multimap, home(), path, options);
  ASSERT_TRUE(plan.solved) << plan.failure;
  EXPECT_GT(plan.checks, 0);
  EXPECT_GE(plan.planned_legs, 1);
  EXPECT_TRUE(plan.path.front().isApprox(home()));

  // The path part follows the waypoints within their tolerance, torch down.
  const Eigen::Vector3d a = path.waypoints[0].position, b = path.waypoints[1].position;
  ASSERT_LT(plan.path_start, plan.path.size());
  EXPECT_LT((arm_->T_world_tcp(plan.path[plan.path_start]).translation() - a).norm(), 1e-6);
  EXPECT_LT((arm_->T_world_tcp(plan.path.back()).translation() - b).norm(), 1e-6);
  for (std::size_t i = plan.path_start; i < plan.path.size(); ++i) {
    const Pose T = arm_->T_world_tcp(plan.path[i]);
    const Eigen::Vector3d p = T.translation();
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    EXPECT_LE((a + t * (b - a) - p).norm(), path.waypoints[1].tolerance_m + 1e-9) << "state " << i;
    EXPECT_GT(-T.linear().col(2).z(), std::cos(1e-6)) << "state " << i;
  }

  // Densely on the full map: every state free.
  const RobotStateChecker on_full(*arm_, *map_);
  const Recheck r = recheck(*arm_, on_full, plan.path, 0.001);
  EXPECT_TRUE(r.free) << r.colliding << " of " << r.states << " states collide";
  EXPECT_GT(r.states, plan.path.size());
  EXPECT_GT(r.tcp_length_m, (b - a).norm());
  const RobotMotion motion(*arm_);
  for (std::size_t i = 1; i < plan.path.size(); ++i)
    ASSERT_LE(motion(plan.path[i - 1], plan.path[i]), 0.2) << "state " << i;
}

// An obstacle where the torch's nozzle passes (25 mm above the path: the torch points down, the
// nozzle's face is 15 mm above the wire tip) stops the plan; one at the wire tip does not — the
// wire touches the seam by design, it is no collision shape.
TEST_F(ProcessPlanner, AnObstacleAtTheNozzleIsAFailureNotAPathOneAtTheWireTipIsNot) {
  const ProcessPath path =
      readProcessPath(kSource / "datasets/box_on_pallet/paths/case1_edge_world.yaml");
  const Eigen::Vector3d middle = 0.5 * (path.waypoints[0].position + path.waypoints[1].position);
  const auto planWithVoxelAt = [&](const Eigen::Vector3d& p) {
    octomap::OcTree blocked(*map_);
    blocked.updateNode(octomap::point3d(p.x(), p.y(), p.z()), true);
    blocked.updateInnerOccupancy();
    const RobotStateChecker checker(*arm_, blocked);
    ProcessPlanOptions options;
    options.headings_rad = rankHeadings(*arm_, path, home(), options.sample_step_m, {0.0, M_PI});
    return planProcessPath(*arm_, checker, home(), path, options);
  };
  const ProcessPlan nozzle = planWithVoxelAt(middle + Eigen::Vector3d(0, 0, 0.025));
  EXPECT_FALSE(nozzle.solved);
  EXPECT_NE(nozzle.failure.find("collides with the map (tool"), std::string::npos)
      << nozzle.failure;
  EXPECT_TRUE(nozzle.path.empty());
  const ProcessPlan wire = planWithVoxelAt(middle);
  EXPECT_TRUE(wire.solved) << wire.failure;
}

// FCL as the map's engine gives our engine's verdict on every state (joint vectors within the
// limits), self-collision aside.
TEST_F(ProcessPlanner, FclAsTheMapEngineGivesTheSameVerdicts) {
  const RobotStateChecker ours(*arm_, *map_);
  const RobotStateChecker fcl(*arm_, *map_, MapEngine::Fcl);
  std::mt19937 rng(test::kSeed);
  int colliding = 0;
  for (int i = 0; i < 4000; ++i) {
    Joints q(6);
    for (int j = 0; j < 6; ++j) {
      const auto& limits = arm_->joints()[static_cast<std::size_t>(j)];
      q[j] = std::uniform_real_distribution<double>(limits.lower, limits.upper)(rng);
    }
    const bool free = ours.freeOfMap(q);
    ASSERT_EQ(fcl.freeOfMap(q), free) << i << ": " << ours.explain(q);
    colliding += !free;
  }
  EXPECT_GT(colliding, 50);  // about 2 % of random states touch the box or the deck
  EXPECT_EQ(fcl.checks(), 4000);
}

TEST_F(ProcessPlanner, MotionBoundsEveryShapePointsDisplacement) {
  const RobotMotion motion(*arm_);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto random = [&] {
    Joints q(6);
    for (int j = 0; j < 6; ++j)
      q[j] = arm_->joints()[static_cast<std::size_t>(j)].lower +
             u(rng) * (arm_->joints()[static_cast<std::size_t>(j)].upper -
                       arm_->joints()[static_cast<std::size_t>(j)].lower);
    return q;
  };
  for (int k = 0; k < 200; ++k) {
    const Joints qa = random();
    const Joints qb = qa + 0.05 * (random() - qa);
    const double bound = motion(qa, qb);
    double actual =
        (arm_->T_world_tcp(qb).translation() - arm_->T_world_tcp(qa).translation()).norm();
    const auto sa = arm_->worldShapes(qa), sb = arm_->worldShapes(qb);
    for (std::size_t i = 0; i < sa.size(); ++i)
      actual = std::max(actual,
                        (sb[i].shape.pose.translation() - sa[i].shape.pose.translation()).norm());
    EXPECT_GE(bound + 1e-12, actual) << "pair " << k;
    EXPECT_LE(bound, 10.0 * actual + 1e-3) << "pair " << k;
  }
  EXPECT_EQ(motion(home(), home()), 0.0);
}

}  // namespace
}  // namespace cellmap::planning
