// Self-collision between non-adjacent links, with FCL: the home pose is free, a folded arm
// collides, the ignore list silences a pair, adjacent links are never paired.
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>

#include "stages/robot/robot_yaml.hpp"
#include "stages/robot/self_collision.hpp"
#include "tests/stages/robot/robot_fixtures.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::robot {
namespace {

namespace fs = std::filesystem;

JointVector joints(std::initializer_list<double> values) {
  JointVector q(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (const double v : values) q[i++] = v;
  return q;
}

bool hasPair(const SelfCollision& result, const std::string& a, const std::string& b) {
  for (const auto& [x, y] : result.colliding)
    if ((x == a && y == b) || (x == b && y == a)) return true;
  return false;
}

std::string pairsText(const SelfCollision& result) {
  std::string out;
  for (const auto& [a, b] : result.colliding) out += a + "-" + b + " ";
  return out;
}

// The upper arm tipped forward and down, the forearm folded back: wrist and torch in the foot.
const JointVector kArmFolded = joints({0.0, 1.7, 0.8, 0.0, 0.0, 0.0});

TEST(SelfCollision, CellmapArmHomeIsFreeAndFoldedCollidesWithItsFoot) {
  const RobotModel arm = loadRobot(test::cellmapArmYaml());
  const SelfCollisionChecker checker(arm);
  const SelfCollision home = checker.check(JointVector::Zero(6));
  EXPECT_FALSE(home.collides()) << pairsText(home);
  EXPECT_EQ(home.pairs_checked, arm.collisionPairs().size());
  const SelfCollision folded = checker.check(kArmFolded);
  EXPECT_TRUE(hasPair(folded, "base_link", kToolLink)) << pairsText(folded);
  EXPECT_TRUE(hasPair(folded, "base_link", "link_6")) << pairsText(folded);
  EXPECT_FALSE(hasPair(folded, "link_5", "link_6")) << "adjacent links are not checked";
  const SelfCollision first = checker.check(kArmFolded, true);
  EXPECT_EQ(first.colliding.size(), 1u);
}

TEST(SelfCollision, AdjacentAndFixedTogetherLinksAreNotPaired) {
  const RobotModel arm = loadRobot(test::cellmapArmYaml());
  const auto paired = [&](const std::string& a, const std::string& b) {
    for (const auto& [i, j] : arm.collisionPairs())
      if ((arm.links()[i].name == a && arm.links()[j].name == b) ||
          (arm.links()[i].name == b && arm.links()[j].name == a))
        return true;
    return false;
  };
  EXPECT_FALSE(paired("base_link", "link_1"));
  EXPECT_FALSE(paired("link_3", "link_4"));
  EXPECT_FALSE(paired("link_6", kToolLink));  // the tool is bolted to the flange
  EXPECT_TRUE(paired("base_link", "link_2"));
  EXPECT_TRUE(paired("link_5", kToolLink));
  EXPECT_TRUE(paired("link_4", "link_6"));
}

TEST(SelfCollision, TheIgnoreListSilencesExactlyItsPairs) {
  test::TempDir dir;
  const fs::path folder = test::sourceDir() / "datasets/robots/cellmap_arm";
  const auto yaml = test::writeFile(
      dir / "robot.yaml",
      "urdf: " + (folder / "arm.urdf").string() +
          "\nself_collision:\n  ignore: [[base_link, tool], [link_6, base_link]]\n");
  const RobotModel arm = loadRobot(yaml);
  const SelfCollision folded = SelfCollisionChecker(arm).check(kArmFolded);
  EXPECT_FALSE(hasPair(folded, "base_link", kToolLink));
  EXPECT_FALSE(hasPair(folded, "base_link", "link_6"));
  const SelfCollision unfiltered =
      SelfCollisionChecker(loadRobot(test::cellmapArmYaml())).check(kArmFolded);
  EXPECT_EQ(folded.colliding.size() + 2, unfiltered.colliding.size()) << pairsText(unfiltered);
}

TEST(SelfCollision, KukaKr16HomeIsFreeAndFoldedCollides) {
  test::TempDir dir;
  CELLMAP_REQUIRE_SHARED_DATA(data, "robots/kuka_kr16_2");
  const RobotModel kuka = loadRobot(test::sharedRobotYaml("kuka_kr16_2", dir.path()));
  const SelfCollisionChecker checker(kuka);
  const SelfCollision home = checker.check(JointVector::Zero(6));
  EXPECT_FALSE(home.collides()) << pairsText(home);
  // A3 folded back by 150 deg, the wrist bent down: the wrist in the base and turntable.
  const SelfCollision folded = checker.check(joints({0.0, 0.4, 2.6, 0.0, -2.1, 0.0}));
  EXPECT_TRUE(hasPair(folded, "base_link", "link_5")) << pairsText(folded);
}

TEST(SelfCollision, AbbIrb2400NeedsItsWristPairIgnoredThenHomeIsFreeAndFoldedCollides) {
  test::TempDir dir;
  CELLMAP_REQUIRE_SHARED_DATA(data, "robots/abb_irb2400");
  // Its link_4 mesh is the forearm with the wrist fork, which always encloses link_6's: MoveIt's
  // configuration for this robot disables the pair too.
  const RobotModel plain = loadRobot(test::sharedRobotYaml("abb_irb2400", dir.path()));
  EXPECT_TRUE(hasPair(SelfCollisionChecker(plain).check(JointVector::Zero(6)), "link_4", "link_6"));
  const RobotModel abb = loadRobot(test::sharedRobotYaml(
      "abb_irb2400", dir.path(), "self_collision: {ignore: [[link_4, link_6]]}\n"));
  const SelfCollisionChecker checker(abb);
  const SelfCollision home = checker.check(JointVector::Zero(6));
  EXPECT_FALSE(home.collides()) << pairsText(home);
  const SelfCollision folded = checker.check(joints({0.0, 1.65, 1.05, 0.0, -1.2, 0.0}));
  EXPECT_TRUE(hasPair(folded, "base_link", "link_4")) << pairsText(folded);
}

TEST(SelfCollision, CheckTimeOnRandomJoints) {  // a measurement, printed, not asserted
  test::TempDir dir;
  std::vector<std::pair<std::string, fs::path>> robots{{"cellmap_arm", test::cellmapArmYaml()}};
  for (const std::string name : {"kuka_kr16_2", "abb_irb2400"}) {
    const auto yaml =
        test::sharedRobotYaml(name, dir.path(), "self_collision: {ignore: [[link_4, link_6]]}\n");
    if (!yaml.empty()) robots.emplace_back(name, yaml);
  }
  for (const auto& [name, yaml] : robots) {
    const RobotModel model = loadRobot(yaml);
    const SelfCollisionChecker checker(model);
    std::mt19937 rng(test::kSeed);
    int colliding = 0;
    const int n = 2000;
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i)
      colliding += checker.check(test::randomJoints(model, rng)).collides();
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
            .count() /
        n;
    std::cout << name << ": " << model.collisionPairs().size() << " link pairs, " << us
              << " us per check (all pairs), " << colliding << " of " << n
              << " random joint vectors self-colliding\n";
    EXPECT_LT(colliding, n);
  }
}

}  // namespace
}  // namespace cellmap::robot
