// URDF to serial chain: fixed joints folded into the links, a side branch riding along, every
// collision geometry with its origin, the default tip, and the errors that name URDF and mesh.
#include <gtest/gtest.h>

#include "pipeline/core/error.hpp"
#include "stages/robot/urdf_chain.hpp"
#include "tests/stages/robot/robot_fixtures.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::robot {
namespace {

namespace fs = std::filesystem;

// base -j1(z)-> l1 -fixed-> l1b -j2(y)-> l2 -j3(prismatic x)-> l3 -fixed-> tip, and a fan on a
// continuous joint hanging from l1. `mesh` is l2's collision mesh filename.
std::string urdfText(const std::string& mesh) {
  return R"(<?xml version="1.0"?>
<robot name="toy">
  <link name="base"><collision><origin xyz="0 0 0.1"/><geometry><box size="0.4 0.3 0.2"/></geometry></collision></link>
  <link name="l1">
    <collision><geometry><sphere radius="0.1"/></geometry></collision>
    <collision><origin xyz="0 0 0.2" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision>
  </link>
  <link name="l1b"/>
  <link name="l2"><collision><origin xyz="0.1 0 0"/><geometry><mesh filename=")" +
         mesh + R"(" scale="0.2 0.1 0.1"/></geometry></collision></link>
  <link name="l3"/>
  <link name="tip"/>
  <link name="fan"><collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <joint name="j1" type="revolute"><origin xyz="0 0 0.5"/><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="0" velocity="1"/></joint>
  <joint name="l1_l1b" type="fixed"><origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/><parent link="l1"/><child link="l1b"/></joint>
  <joint name="j2" type="revolute"><origin xyz="0 0 0.2"/><parent link="l1b"/><child link="l2"/>
    <axis xyz="0 2 0"/><limit lower="-1" upper="2" effort="0" velocity="1"/></joint>
  <joint name="j3" type="prismatic"><origin xyz="0.3 0 0"/><parent link="l2"/><child link="l3"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.4" effort="0" velocity="1"/></joint>
  <joint name="l3_tip" type="fixed"><origin xyz="0.05 0 0"/><parent link="l3"/><child link="tip"/></joint>
  <joint name="fan_joint" type="continuous"><origin xyz="0 0.1 0"/><parent link="l1"/><child link="fan"/><axis xyz="1 0 0"/></joint>
</robot>
)";
}

class UrdfChain : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto cube = test::unitCube();
    (void)test::writeStl(dir_ / "meshes/cube.stl", cube.vertices, cube.triangles);
  }
  fs::path urdf(const std::string& mesh = "meshes/cube.stl") {
    return test::writeFile(dir_ / "toy.urdf", urdfText(mesh));
  }
  test::TempDir dir_;
};

Pose translation(double x, double y, double z) {
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}
Pose rotation(double angle, const Eigen::Vector3d& axis) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  return T;
}

TEST_F(UrdfChain, JointsLinksAndTheDefaultTip) {
  const RobotDescription d = readUrdfChain(urdf());
  EXPECT_EQ(d.name, "toy");
  ASSERT_EQ(d.joints.size(), 3u);
  EXPECT_EQ(d.joints[0].name, "j1");
  EXPECT_EQ(d.joints[1].name, "j2");
  EXPECT_TRUE(d.joints[1].axis.isApprox(Eigen::Vector3d::UnitY())) << "normalized";
  EXPECT_EQ(d.joints[2].type, Joint::Type::Prismatic);
  EXPECT_DOUBLE_EQ(d.joints[2].upper, 0.4);
  EXPECT_EQ(d.links[d.tip].name, "tip");
  std::vector<std::string> names;
  for (const auto& link : d.links) names.push_back(link.name);
  EXPECT_EQ(names, (std::vector<std::string>{"base", "l1", "l1b", "l2", "l3", "tip", "fan"}));
  EXPECT_EQ(d.links[6].frame, d.links[1].frame) << "the fan rides on l1";
}

TEST_F(UrdfChain, ForwardKinematicsComposesOriginsAxesAndFixedJoints) {
  RobotDescription d = readUrdfChain(urdf());
  d.T_world_base = translation(1, 2, 3);
  const RobotModel model(d);
  JointVector q(3);
  q << 0.3, -0.7, 0.25;
  const Pose expected = translation(1, 2, 3) * translation(0, 0, 0.5) *
                        rotation(0.3, Eigen::Vector3d::UnitZ()) * translation(0.1, 0, 0) *
                        rotation(M_PI / 2, Eigen::Vector3d::UnitZ()) * translation(0, 0, 0.2) *
                        rotation(-0.7, Eigen::Vector3d::UnitY()) * translation(0.3, 0, 0) *
                        translation(0.25, 0, 0) * translation(0.05, 0, 0);
  EXPECT_TRUE(test::poseNear(model.T_world_tip(q), expected, 1e-12, 1e-12));
  EXPECT_TRUE(test::poseNear(model.linkPoses(q)[model.linkIndex("tip")], expected, 1e-12, 1e-12));
  EXPECT_THROW((void)model.T_world_tip(JointVector::Zero(6)), Error);
}

TEST_F(UrdfChain, WorldShapesCarryTheirLinkAndCollisionOrigin) {
  RobotDescription d = readUrdfChain(urdf());
  d.tool_shapes.push_back({collision::Sphere{0.01}, translation(0, 0, 0.1)});
  const RobotModel model(d);
  JointVector q(3);
  q << 0.5, 0.2, 0.1;
  const auto shapes = model.worldShapes(q);
  std::vector<std::string> owners;
  for (const auto& s : shapes) owners.push_back(s.link);
  EXPECT_EQ(owners, (std::vector<std::string>{"base", "l1", "l1", "l2", "fan", kToolLink}));
  EXPECT_TRUE(std::holds_alternative<collision::Box>(shapes[0].shape.geometry));
  EXPECT_TRUE(std::holds_alternative<collision::ConvexHull>(shapes[2].shape.geometry))
      << "cylinder";
  EXPECT_TRUE(std::holds_alternative<collision::ConvexHull>(shapes[3].shape.geometry)) << "mesh";
  const auto poses = model.linkPoses(q);
  EXPECT_TRUE(test::poseNear(shapes[0].shape.pose, translation(0, 0, 0.1), 1e-12, 1e-12));
  EXPECT_TRUE(test::poseNear(
      shapes[2].shape.pose,
      poses[1] * translation(0, 0, 0.2) * rotation(M_PI / 2, Eigen::Vector3d::UnitX()), 1e-12,
      1e-12));
  EXPECT_TRUE(
      test::poseNear(shapes[3].shape.pose, poses[3] * translation(0.1, 0, 0), 1e-12, 1e-12));
  EXPECT_TRUE(test::poseNear(shapes[5].shape.pose, model.T_world_tip(q) * translation(0, 0, 0.1),
                             1e-12, 1e-12));
  const auto& mesh = std::get<collision::ConvexHull>(shapes[3].shape.geometry);
  EXPECT_EQ(mesh.vertices.size(), 8u);
}

TEST_F(UrdfChain, LinksWithoutShapesAreSeeThroughForAdjacency) {
  const RobotModel model(readUrdfChain(urdf()));
  std::vector<std::string> pairs;
  for (const auto& [i, j] : model.collisionPairs())
    pairs.push_back(model.links()[i].name + "-" + model.links()[j].name);
  // l2 hangs from the bare l1b, so it is adjacent to l1; the fan moves with l1 (never checked
  // against it) but is checked against the base and l2.
  EXPECT_EQ(pairs, (std::vector<std::string>{"base-l2", "base-fan", "l2-fan"}));
}

TEST_F(UrdfChain, BaseAndTipCanBeNamed) {
  const RobotDescription d = readUrdfChain(urdf(), "l1", "l2");
  ASSERT_EQ(d.joints.size(), 1u);
  EXPECT_EQ(d.joints[0].name, "j2");
  EXPECT_EQ(d.links[d.tip].name, "l2");
}

TEST_F(UrdfChain, ErrorsNameTheUrdfAndWhatIsWrong) {
  const auto expectError = [&](const auto& call, const std::string& text,
                               const std::string& key = {}) {
    try {
      call();
      ADD_FAILURE() << "no error; expected one saying " << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().file, (dir_ / "toy.urdf").string()) << e.what();
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
      if (!key.empty()) {
        EXPECT_EQ(e.where().key, key) << e.what();
      }
    }
  };
  const fs::path good = urdf();
  expectError([&] { (void)readUrdfChain(good, {}, "nowhere"); }, "no link named 'nowhere'",
              "tip_link");
  expectError([&] { (void)readUrdfChain(good, "l2", "l1"); }, "does not hang below", "tip_link");
  const fs::path missing = urdf("meshes/absent.stl");
  expectError([&] { (void)readUrdfChain(missing); }, "mesh meshes/absent.stl does not exist");
  const fs::path package = urdf("package://toy/meshes/cube.stl");
  expectError([&] { (void)readUrdfChain(package); }, "package://");
  test::writeFile(dir_ / "toy.urdf", "<robot name='broken'><link name='a'/>");
  expectError([&] { (void)readUrdfChain(dir_ / "toy.urdf"); }, "not a valid URDF");
}

TEST_F(UrdfChain, ANonConvexMeshIsRefusedNamingTheMesh) {
  auto cube = test::unitCube();
  cube.vertices[7] = Eigen::Vector3d(0.5, 0.5, 0.5);
  (void)test::writeStl(dir_ / "meshes/dented.stl", cube.vertices, cube.triangles);
  try {
    (void)readUrdfChain(urdf("meshes/dented.stl"));
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dented.stl"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not convex"), std::string::npos) << e.what();
  }
}

TEST(UrdfChainShared, TheRosIndustrialModelsReadAsSixJointChainsToTool0) {
  for (const auto& [folder, file] :
       {std::pair<std::string, std::string>{"robots/kuka_kr16_2", "kr16_2_collision.urdf"},
        {"robots/abb_irb2400", "irb2400_collision.urdf"}}) {
    CELLMAP_REQUIRE_SHARED_DATA(data, folder);
    const RobotDescription d = readUrdfChain(data / file);
    EXPECT_EQ(d.joints.size(), 6u);
    EXPECT_EQ(d.links[d.tip].name, "tool0");
    std::size_t meshes = 0;
    for (const auto& link : d.links)
      for (const auto& s : link.shapes)
        meshes += std::holds_alternative<collision::ConvexHull>(s.geometry);
    EXPECT_EQ(meshes, 7u) << folder;
  }
}

}  // namespace
}  // namespace cellmap::robot
