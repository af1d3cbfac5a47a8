// `cellmap check` as a user runs it: a map file with a known obstacle where cellmap_arm's torch
// is at one joint vector, and the exit codes 0 (free), 1 (collides / unreachable), 2 (bad input)
// with what it prints.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "stages/robot/robot_yaml.hpp"
#include "tests/support/cli_run.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;

const fs::path kArm = test::sourceDir() / "datasets/robots/cellmap_arm/robot.yaml";

using test::CliRun;
const auto cellmap = test::cellmapCli;

class CheckCli : public ::testing::Test {
 protected:
  void SetUp() override {
    // A 4 cm cube of 1 cm voxels around the TCP at joints 0,0,0,0,45,0 (degrees).
    const robot::RobotModel arm = robot::loadRobot(kArm);
    robot::JointVector q = robot::JointVector::Zero(6);
    q[4] = M_PI / 4;
    const Eigen::Vector3d tcp = arm.T_world_tcp(q).translation();
    octomap::OcTree tree(0.01);
    for (double x = -0.02; x <= 0.02; x += 0.01)
      for (double y = -0.02; y <= 0.02; y += 0.01)
        for (double z = -0.02; z <= 0.02; z += 0.01)
          tree.updateNode(
              octomap::point3d(static_cast<float>(tcp.x() + x), static_cast<float>(tcp.y() + y),
                               static_cast<float>(tcp.z() + z)),
              true);
    tree.updateInnerOccupancy();
    map_ = (dir_ / "map.bt").string();
    ASSERT_TRUE(tree.writeBinary(map_));
    base_ = "check " + map_ + " --robot " + kArm.string();
  }
  test::TempDir dir_;
  std::string map_, base_;
};

TEST_F(CheckCli, OneStateFreeOrColliding) {
  const CliRun hit = cellmap(base_ + " --joints 0,0,0,0,45,0");
  EXPECT_EQ(hit.code, 1) << hit.out;
  EXPECT_NE(hit.out.find("tool collides with the voxel"), std::string::npos) << hit.out;
  const CliRun free = cellmap(base_ + " --joints '180,0,0,0,45 deg,0'");
  EXPECT_EQ(free.code, 0) << free.out;
  EXPECT_NE(free.out.find("free"), std::string::npos) << free.out;
  const CliRun json = cellmap(base_ + " --joints 0,0,0,0,45,0 --json --fcl");
  EXPECT_EQ(json.code, 1);
  EXPECT_NE(json.out.find("\"fcl_collides\": true"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"link\": \"tool\""), std::string::npos) << json.out;
}

TEST_F(CheckCli, AQueryComputesWhatItAsksAndSaysWhatItLeftOut) {
  const CliRun hit = cellmap(base_ + " --joints=-0,0,0,0,45,0 --query collision --json");
  EXPECT_EQ(hit.code, 1) << hit.out;
  EXPECT_NE(hit.out.find("\"link\": \"tool\""), std::string::npos) << hit.out;
  EXPECT_NE(hit.out.find("\"not_computed\": [\n      \"self\",\n      \"clearance\"\n    ]"),
            std::string::npos)
      << hit.out;
  EXPECT_EQ(hit.out.find("clearance_m"), std::string::npos) << hit.out;
  EXPECT_EQ(hit.out.find("self_collision"), std::string::npos) << hit.out;
  // The joints as written, beside their value in degrees; a negative first one after '='.
  EXPECT_NE(hit.out.find("\"joints\": [\n      \"-0\","), std::string::npos) << hit.out;
  const CliRun self = cellmap(base_ + " --joints '180,0,0,0,45 deg,0' --query self");
  EXPECT_EQ(self.code, 0) << self.out;
  EXPECT_NE(self.out.find("state: free; not computed: collision, clearance"), std::string::npos)
      << self.out;
  const CliRun negative = cellmap(base_ + " --joints=-41,0,0,0,45,0 --json");
  EXPECT_NE(negative.out.find("\"-41\""), std::string::npos) << negative.out;
  EXPECT_NE(negative.out.find("check: map read in"), std::string::npos) << negative.out;
}

TEST_F(CheckCli, StatesFileNamesTheLineOfAWrongJointCount) {
  test::writeFile(dir_ / "states.txt", "# free, then colliding\n180 0 0 0 45 0\n\n0,0,0,0,45,0\n");
  const CliRun both = cellmap(base_ + " --states " + (dir_ / "states.txt").string());
  EXPECT_EQ(both.code, 1) << both.out;
  EXPECT_NE(both.out.find("line 2: free"), std::string::npos) << both.out;
  EXPECT_NE(both.out.find("line 4: NOT FREE"), std::string::npos) << both.out;
  test::writeFile(dir_ / "bad.txt", "180 0 0 0 45 0\n0 0 0 0 45\n");
  const CliRun bad = cellmap(base_ + " --states " + (dir_ / "bad.txt").string());
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("bad.txt:2"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("expected 6 joint values for cellmap_arm, got 5"), std::string::npos)
      << bad.out;
}

TEST_F(CheckCli, APathThroughTheObstacleAndOneOutOfReach) {
  const CliRun through = cellmap(
      base_ + " --path " +
      (test::sourceDir() / "datasets/box_on_pallet/paths/" / "case1_edge_world.yaml").string() +
      " --step 2mm");
  EXPECT_EQ(through.code, 0) << "the cube is not on case 1: " << through.out;
  EXPECT_NE(through.out.find("171 tool poses every 2.00 mm: 0 unreachable, 0 colliding"),
            std::string::npos)
      << through.out;
  // The torch down given as a tool orientation is the default; with --heading it is refused.
  const std::string case1 =
      (test::sourceDir() / "datasets/box_on_pallet/paths/case1_edge_world.yaml").string();
  const CliRun down =
      cellmap(base_ + " --path " + case1 + " --step 2mm --tool-orientation 0,1,0,0");
  EXPECT_EQ(down.code, 0) << down.out;
  EXPECT_NE(down.out.find("171 tool poses every 2.00 mm: 0 unreachable, 0 colliding"),
            std::string::npos)
      << down.out;
  const CliRun both =
      cellmap(base_ + " --path " + case1 + " --tool-orientation 180,0,0 --heading 10");
  EXPECT_EQ(both.code, 2) << both.out;
  EXPECT_NE(both.out.find("--tool-orientation"), std::string::npos) << both.out;
  test::writeFile(dir_ / "far.yaml",
                  "frame: world\nunits: m\nwaypoints:\n  - {position: [0, 1.5, 0.4]}\n"
                  "  - {position: [0.1, 1.5, 0.4]}\n");
  const CliRun far = cellmap(base_ + " --path " + (dir_ / "far.yaml").string() + " --json");
  EXPECT_EQ(far.code, 1) << far.out;
  EXPECT_NE(far.out.find("\"unreachable\": 101"), std::string::npos) << far.out;
}

TEST_F(CheckCli, BadInputIsExitCode2WithOneMessage) {
  const CliRun missing_map = cellmap("check " + (dir_ / "none.bt").string() + " --robot " +
                                     kArm.string() + " --joints 0,0,0,0,0,0");
  EXPECT_EQ(missing_map.code, 2) << missing_map.out;
  EXPECT_NE(missing_map.out.find("none.bt"), std::string::npos) << missing_map.out;
  const CliRun missing_robot =
      cellmap("check " + map_ + " --robot " + (dir_ / "robot.yaml").string() + " --joints 0");
  EXPECT_EQ(missing_robot.code, 2) << missing_robot.out;
  EXPECT_NE(missing_robot.out.find("robot.yaml"), std::string::npos) << missing_robot.out;
  const CliRun count = cellmap(base_ + " --joints 0,0,0");
  EXPECT_EQ(count.code, 2) << count.out;
  EXPECT_NE(count.out.find("--joints"), std::string::npos) << count.out;
  EXPECT_NE(count.out.find("expected 6 joint values"), std::string::npos) << count.out;
  const CliRun none = cellmap(base_);
  EXPECT_EQ(none.code, 2) << none.out;
  EXPECT_NE(none.out.find("exactly one of --joints, --states, --path"), std::string::npos);
  const CliRun part =
      cellmap(base_ + " --path " +
              (test::sourceDir() / "datasets/box_on_pallet/process_path.yaml").string());
  EXPECT_EQ(part.code, 2) << part.out;
  EXPECT_NE(part.out.find("part frame"), std::string::npos) << part.out;
}

}  // namespace
}  // namespace cellmap
