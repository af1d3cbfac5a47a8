// Forward and inverse kinematics on all three robots: the OPW model against the URDF chain, and
// FK(IK(T)) == T with the original joint vector among the solutions.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>

#include "stages/robot/robot_yaml.hpp"
#include "tests/stages/robot/robot_fixtures.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::robot {
namespace {

namespace fs = std::filesystem;

// A base pose and a TCP off the flange, so the world transforms are part of every check.
const std::string kCellAndTool =
    R"(base: {position: [1.0, 2.0, 0.5], orientation: [0, 0, 0.2588190451, 0.9659258263]}
tool: {tcp: {position: [0.02, -0.01, 0.3], orientation: [0.1305261922, 0, 0, 0.9914448614]}}
)";

class Kinematics : public ::testing::TestWithParam<std::string> {
 protected:
  /// The robot under test, or nullopt (and the test skipped) when its data is absent.
  std::optional<RobotModel> load() {
    if (GetParam() == "cellmap_arm") return loadRobot(test::cellmapArmYaml());
    const fs::path yaml = test::sharedRobotYaml(GetParam(), dir_.path(), kCellAndTool);
    if (yaml.empty()) return std::nullopt;
    return loadRobot(yaml);
  }
  test::TempDir dir_;
};

#define LOAD_OR_SKIP(model)                                                           \
  const auto model = load();                                                          \
  if (!model)                                                                         \
  GTEST_SKIP() << "../shared/data/robots/" << GetParam()                              \
               << " is absent beside this checkout (it exists only in the project's " \
                  "workplace); skipping the test on the real robot"

TEST_P(Kinematics, OpwForwardEqualsUrdfChain) {
  LOAD_OR_SKIP(model);
  const auto [m, rad] = model->opwAgreement(2000);
  std::cout << GetParam() << ": OPW vs URDF FK over 2000 q: " << m << " m, " << rad << " rad\n";
  EXPECT_LT(m, 1e-11);
  EXPECT_LT(rad, 1e-11);
}

TEST_P(Kinematics, InverseOfForwardGivesThePoseBackAndTheJointsAmongTheSolutions) {
  LOAD_OR_SKIP(model);
  std::mt19937 rng(test::kSeed);
  std::size_t solutions = 0, poses = 0;
  double worst_m = 0.0, worst_rad = 0.0;
  for (int trial = 0; trial < 500; ++trial) {
    const JointVector q = test::randomJoints(*model, rng);
    if (std::abs(std::sin(q[4])) < 1e-3) continue;  // at the wrist singularity q4, q6 mix
    const Pose T = model->T_world_tcp(q);
    const auto all = model->inverse(T);
    ASSERT_FALSE(all.empty()) << "no solution for q = " << q.transpose();
    ++poses;
    solutions += all.size();
    double closest = 1e9;
    for (const auto& s : all) {
      EXPECT_TRUE(model->withinLimits(s)) << s.transpose();
      const Pose T_s = model->T_world_tcp(s);
      worst_m = std::max(worst_m, translationDistance(T_s, T));
      worst_rad = std::max(worst_rad, rotationAngle(T_s, T));
      closest = std::min(closest, (s - q).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(closest, 1e-7) << "q = " << q.transpose() << " is not among the solutions";
  }
  std::cout << GetParam() << ": " << poses << " poses, " << solutions
            << " solutions within the limits (with 2 pi twins), FK(IK(T)) off by at most "
            << worst_m << " m, " << worst_rad << " rad\n";
  EXPECT_LT(worst_m, 1e-9);
  EXPECT_LT(worst_rad, 1e-9);
}

TEST_P(Kinematics, AtTheWristSingularityTheSolutionsStillReachThePose) {
  LOAD_OR_SKIP(model);
  std::mt19937 rng(test::kSeed + 2);
  for (int trial = 0; trial < 50; ++trial) {
    JointVector q = test::randomJoints(*model, rng);
    q[4] = 0.0;  // axes 4 and 6 in line: only their sum is fixed
    const Pose T = model->T_world_tcp(q);
    const auto all = model->inverse(T);
    ASSERT_FALSE(all.empty()) << q.transpose();
    for (const auto& s : all) EXPECT_TRUE(test::poseNear(model->T_world_tcp(s), T, 1e-9, 1e-9));
  }
}

TEST_P(Kinematics, APoseOutOfReachHasNoSolution) {
  LOAD_OR_SKIP(model);
  Pose far = model->T_world_base();
  far.translation() += Eigen::Vector3d(5.0, 0.0, 0.0);
  EXPECT_TRUE(model->inverse(far).empty());
}

TEST_P(Kinematics, SolveTimePerPose) {  // a measurement, printed, not asserted
  LOAD_OR_SKIP(model);
  std::mt19937 rng(test::kSeed + 1);
  std::vector<Pose> targets;
  for (int i = 0; i < 2000; ++i)
    targets.push_back(model->T_world_tcp(test::randomJoints(*model, rng)));
  std::size_t found = 0, configurations = 0;
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::vector<JointVector>> all;
  for (const auto& T : targets) all.push_back(model->inverse(T));
  const double us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count() /
      targets.size();
  for (const auto& solutions : all) {
    // Configurations: the solutions that differ by more than whole turns of a joint.
    std::vector<JointVector> distinct;
    for (const auto& s : solutions) {
      const bool twin = std::any_of(distinct.begin(), distinct.end(), [&](const JointVector& d) {
        const JointVector turns = (s - d) / (2.0 * M_PI);
        return (turns - turns.array().round().matrix()).cwiseAbs().maxCoeff() < 1e-9;
      });
      if (!twin) distinct.push_back(s);
    }
    found += solutions.size();
    configurations += distinct.size();
  }
  std::cout << GetParam() << ": IK " << us << " us per pose, " << double(found) / targets.size()
            << " solutions per pose (" << double(configurations) / targets.size()
            << " configurations, the rest their 2 pi twins)\n";
  EXPECT_GT(found, 0u);
}

INSTANTIATE_TEST_SUITE_P(Robots, Kinematics,
                         ::testing::Values("cellmap_arm", "kuka_kr16_2", "abb_irb2400"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace cellmap::robot
