// ROBOT.yaml: the shipped cellmap_arm reads as documented; wrong keys, values and OPW parameters
// are ConfigErrors naming file:line:key; a broken URDF or mesh is an InputError.
#include <gtest/gtest.h>

#include <algorithm>
#include <variant>

#include "pipeline/core/error.hpp"
#include "stages/robot/robot_yaml.hpp"
#include "tests/stages/robot/robot_fixtures.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::robot {
namespace {

namespace fs = std::filesystem;

const fs::path kArmUrdf = test::sourceDir() / "datasets/robots/cellmap_arm/arm.urdf";

TEST(RobotYaml, TheShippedArmReadsAsItsFileSays) {
  const RobotModel arm = loadRobot(test::cellmapArmYaml());
  EXPECT_EQ(arm.name(), "cellmap_arm");
  EXPECT_EQ(arm.dof(), 6u);
  EXPECT_TRUE(arm.opw().has_value());
  EXPECT_NEAR(arm.opw()->c1, 0.675, 1e-15) << "675 mm read as m";
  EXPECT_NEAR(arm.opw()->offsets[2], -M_PI / 2, 1e-15) << "-90 deg read as rad";
  EXPECT_TRUE(arm.T_world_base().translation().isApprox(Eigen::Vector3d(0, -1.2, 0)));
  const auto& tool = arm.links().back();
  EXPECT_EQ(tool.name, kToolLink);
  EXPECT_EQ(tool.shapes.size(), 3u);
  EXPECT_NEAR(arm.T_tip_tcp().translation().z(), 0.42517, 1e-5);
  // At home the flange points ahead of the robot (+y in the cell) and the TCP is beyond it.
  const JointVector home = JointVector::Zero(6);
  const Pose flange = arm.T_world_tip(home);
  EXPECT_TRUE(flange.linear().col(2).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_NEAR(flange.translation().y(), -1.2 + 0.26 + 0.25 + 0.42 + 0.158, 1e-12);
  EXPECT_NEAR(flange.translation().z(), 0.675 + 0.68 - 0.035, 1e-12);
  EXPECT_GT(arm.T_world_tcp(home).translation().y(), flange.translation().y() + 0.3);

  // Its rest pose: 90 deg read as rad, the flange pointing down, the wrist centre (c4 above the
  // flange) 1.32 m above the floor, the TCP above the box's rim (0.394 m) by more than 0.3 m.
  ASSERT_TRUE(arm.home().has_value());
  EXPECT_TRUE(arm.homeOrZero().isApprox(*arm.home()));
  JointVector rest = JointVector::Zero(6);
  rest[4] = M_PI / 2;
  EXPECT_TRUE(arm.home()->isApprox(rest, 1e-15));
  const Pose rest_flange = arm.T_world_tip(rest);
  EXPECT_TRUE(rest_flange.linear().col(2).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_NEAR(rest_flange.translation().z() + 0.158, 0.675 + 0.68 - 0.035, 1e-12);
  EXPECT_GT(arm.T_world_tcp(rest).translation().z(), 0.394 + 0.3);
}

// The wire's stick-out is not a collision shape: every tool shape keeps at least the 15 mm of
// stick-out from the TCP (the nozzle's face is that far), so a torch whose wire touches the seam
// is not a collision, and the nozzle's rounded end is exactly there.
TEST(RobotYaml, TheTorchShapesEndAtTheNozzleFace15MmShortOfTheTcp) {
  const RobotModel arm = loadRobot(test::cellmapArmYaml());
  const Eigen::Vector3d tcp = arm.T_tip_tcp().translation();
  double nearest = 1e9;
  for (const collision::Shape& s : arm.links().back().shapes) {
    const Eigen::Vector3d local = s.pose.inverse() * tcp;
    if (const auto* c = std::get_if<collision::Capsule>(&s.geometry)) {
      const double z = std::clamp(local.z(), -0.5 * c->length, 0.5 * c->length);
      nearest = std::min(nearest, (local - Eigen::Vector3d(0, 0, z)).norm() - c->radius);
    } else if (const auto* b = std::get_if<collision::Box>(&s.geometry)) {
      const Eigen::Vector3d outside = (local.cwiseAbs() - 0.5 * b->size).cwiseMax(0.0);
      nearest = std::min(nearest, outside.norm());
    }
  }
  EXPECT_NEAR(nearest, 0.015, 2e-6);
  // Along the TCP's z axis (the wire), 15 mm back is the neck capsule's tip.
  const auto& neck = arm.links().back().shapes.back();
  const auto& capsule = std::get<collision::Capsule>(neck.geometry);
  const Eigen::Vector3d tip =
      neck.pose * Eigen::Vector3d(0, 0, 0.5 * capsule.length + capsule.radius);
  EXPECT_NEAR((tip - (arm.T_tip_tcp() * Eigen::Vector3d(0, 0, -0.015))).norm(), 0.0, 2e-6);
}

class RobotYamlErrors : public ::testing::Test {
 protected:
  fs::path write(const std::string& text) {
    return test::writeFile(dir_ / "robot.yaml", "urdf: " + kArmUrdf.string() + "\n" + text);
  }
  /// Loads and expects an error of type E whose message has `text`, at `line` and `key`.
  template <typename E>
  void expectError(const fs::path& file, const std::string& text, int line,
                   const std::string& key) {
    try {
      (void)loadRobot(file);
      ADD_FAILURE() << "no error; expected " << text;
    } catch (const E& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
      EXPECT_EQ(e.where().file, file.string()) << e.what();
      EXPECT_EQ(e.where().line, line) << e.what();
      EXPECT_EQ(e.where().key, key) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "wrong error type: " << e.what();
    }
  }
  test::TempDir dir_;
};

TEST_F(RobotYamlErrors, AnUnknownKeyIsAConfigErrorWithFileLineAndKey) {
  expectError<ConfigError>(write("bsae: {position: [0, 0, 0]}\n"), "unknown key", 2, "bsae");
  expectError<ConfigError>(write("tool:\n  shapes:\n    - {type: sphere, radius: 0.1 m}\n    - "
                                 "{type: capsule, radius: 0.1 m, lenght: 0.2 m}\n"),
                           "unknown key", 5, "tool.shapes[1].lenght");
  expectError<ConfigError>(write("tool:\n  shapes:\n    - {type: cone, radius: 0.1 m}\n"),
                           "expected sphere, capsule, box or cylinder", 4, "tool.shapes[0].type");
  expectError<ConfigError>(write("tool: {shapes: [{type: sphere, radius: -1 mm}]}\n"),
                           "must be > 0", 2, "tool.shapes[0].radius");
}

TEST_F(RobotYamlErrors, OpwParametersThatDisagreeWithTheUrdfAreRefused) {
  const std::string opw =
      "kinematics:\n  opw: {a1: 0.26 m, a2: -0.035 m, c1: 0.675 m, c2: 0.68 m, c3: 0.67 m, "
      "c4: 0.158 m, "
      "offsets: [0, 0, -90 deg, 0, 0, 0]}\n";
  expectError<ConfigError>(write(opw), "disagree with the URDF chain", 3, "kinematics.opw");
  expectError<ConfigError>(
      write("kinematics:\n  opw: {a1: 0.26 m, a2: 0.035 m, c1: 0.675 m, c2: 0.68 m, c3: 0.67 m, "
            "c4: 0.158 m, "
            "sign_corrections: [1, 1, 2, 1, 1, 1]}\n"),
      "must be 1 or -1", 3, "kinematics.opw.sign_corrections[2]");
}

TEST_F(RobotYamlErrors, BaseAndTipLinksMustBeInTheUrdf) {
  expectError<ConfigError>(write("tip_link: flange\n"), "no link named 'flange'", 2, "tip_link");
  expectError<ConfigError>(write("base_link: link_3\ntip_link: link_1\n"), "does not hang below", 3,
                           "tip_link");
}

TEST_F(RobotYamlErrors, AHomeOfTheWrongSizeOrOutsideTheLimitsNamesTheKey) {
  expectError<ConfigError>(write("home: [0, 0, 0]\n"), "expected 6 joint angles", 2, "home");
  expectError<ConfigError>(write("home: [0, 0, 0, 0, 140 deg, 0]\n"),
                           "joint 5 (joint_5) at 140 deg is outside its limits", 2, "home");
  expectError<ConfigError>(write("\nhome: [0, 0, 0, 0, ninety, 0]\n"), "expected an angle", 3,
                           "home[4]");
  expectError<ConfigError>(write("home: 0\n"), "expected a list of joint angles", 2, "home");
  const RobotModel no_home = loadRobot(write(""));
  EXPECT_FALSE(no_home.home().has_value());
  EXPECT_TRUE(no_home.homeOrZero().isApprox(JointVector::Zero(6)));
}

TEST_F(RobotYamlErrors, IgnorePairsMustNameLinks) {
  expectError<ConfigError>(write("self_collision: {ignore: [[link_1, link_9]]}\n"),
                           "no link named 'link_9'", 2, "self_collision.ignore");
}

TEST_F(RobotYamlErrors, AMissingUrdfOrToolMeshIsAnInputError) {
  const auto missing = test::writeFile(dir_ / "robot.yaml", "urdf: nowhere/arm.urdf\n");
  try {
    (void)loadRobot(missing);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, (dir_ / "nowhere/arm.urdf").string()) << "relative to the yaml";
  }
  expectError<InputError>(write("tool: {mesh: torch.stl}\n"), "tool mesh", 2, "tool.mesh");
}

TEST_F(RobotYamlErrors, AToolMeshBesideTheYamlBecomesAToolShape) {
  const auto cube = test::unitCube();
  (void)test::writeStl(dir_ / "torch.stl", cube.vertices, cube.triangles);
  const RobotModel arm = loadRobot(write("tool: {mesh: torch.stl, tcp: {position: [0, 0, 1]}}\n"));
  ASSERT_EQ(arm.links().back().shapes.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<collision::ConvexHull>(arm.links().back().shapes[0].geometry));
  EXPECT_TRUE(arm.T_tip_tcp().linear().isIdentity()) << "orientation optional";
  EXPECT_FALSE(arm.opw().has_value());
  EXPECT_THROW((void)arm.inverse(Pose::Identity()), Error) << "no IK without OPW parameters";
}

}  // namespace
}  // namespace cellmap::robot
