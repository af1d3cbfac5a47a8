// plan.check_path on the default dataset: the box_on_pallet map built from the shipped recording
// as config/paper_case1.yaml builds it, the paper's Multimap 1 around each test case
// (multimap.build), and the shipped cellmap_arm checked along case 1 (the box's top edge) and case
// 2 (into the box).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "pipeline/process_path_io.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/all_stages.hpp"
#include "stages/check/stage/check_stages.hpp"
#include "stages/mapping/mapping_stages.hpp"
#include "tests/stages/collision/collision_test_maps.hpp"
#include "tests/support/doc_numbers.hpp"
#include "tests/support/stage_harness.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;

const fs::path kArm = test::sourceDir() / "datasets/robots/cellmap_arm/robot.yaml";

class CheckPathOnBoxOnPallet : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    map_ = collision::test::boxOnPalletMap(test::sourceDir(), {-0.9, -0.7, -0.05}, {0.9, 0.7, 1.0})
               .release();
  }
  static void TearDownTestSuite() {
    delete map_;
    map_ = nullptr;
  }

  /// Runs multimap.build (Multimap 1) and plan.check_path on the path file; the stage's stats.
  nlohmann::json check(const std::string& path_file, const std::string& keys,
                       octomap::OcTree* map = nullptr) {
    Registry registry;
    registerAllStages(registry);
    Artifacts artifacts;
    artifacts.put("octree",
                  std::shared_ptr<octomap::OcTree>(map ? map : map_, [](octomap::OcTree*) {}));
    artifacts.put("path",
                  readProcessPath(test::sourceDir() / "datasets/box_on_pallet/paths" / path_file));
    (void)test::runStage(registry, "multimap.build",
                         "radii: [70 mm, 140 mm, 250 mm]\nmin_voxel: 40 mm\nmax_voxel: 300 mm\n",
                         artifacts, dir_.path());
    const test::StageRun run =
        test::runStage(registry, "plan.check_path", "robot: " + kArm.string() + "\n" + keys,
                       artifacts, dir_.path());
    EXPECT_EQ(run.files.size(), 1u);
    std::ifstream in(dir_.path() / "path_check.json");
    const nlohmann::json file = nlohmann::json::parse(in);
    EXPECT_EQ(file["poses"], run.stats["poses"]);
    for (const auto& w : run.warnings) std::cout << "  warning: " << w << "\n";
    return file;
  }

  test::TempDir dir_;
  static octomap::OcTree* map_;
};

octomap::OcTree* CheckPathOnBoxOnPallet::map_ = nullptr;

/// Whether a voxel (centre, size) lies on the box's walls, rim or floor: the 10 mm shell of its
/// 400 x 300 x 250 mm outside (box frame, ground_truth.yaml's true pose), widened by the voxel
/// and 3 mm of noise.
bool onTheBox(const nlohmann::json& voxel) {
  static const Pose T_world_box =
      YamlNode::loadFile(test::sourceDir() /
                         "datasets/box_on_pallet/ground_truth.yaml")["T_world_part"]
          .asPose();
  const auto& c = voxel["center_m"];
  const Eigen::Vector3d p =
      T_world_box.inverse() *
      Eigen::Vector3d(c[0].get<double>(), c[1].get<double>(), c[2].get<double>());
  const double m = voxel["size_m"].get<double>() / 2 + 0.003;
  const bool in_outer =
      std::abs(p.x()) <= 0.2 + m && std::abs(p.y()) <= 0.15 + m && p.z() >= -m && p.z() <= 0.25 + m;
  const bool in_inner =
      std::abs(p.x()) < 0.19 - m && std::abs(p.y()) < 0.14 - m && p.z() > 0.01 + m;
  return in_outer && !in_inner;
}

/// Case 1 (along the top edge of the -y wall, 20 mm above the rim) and case 2 (down the middle
/// into the box, to 70 mm above its floor), torch down: the shipped arm reaches every pose
/// without self-collision or a configuration flip. In the full-resolution map the torch does
/// hit voxels — but none of the box: they are the recording's outliers (0.0005 per ray,
/// "anywhere in the measuring range", datasets/box_on_pallet/README.md), which the default
/// pipeline does not filter, floating above the edge and inside the box. The Multimap, being
/// conservative, collides at every pose the source map collides at (the same IK states).
class CheckPathCases : public CheckPathOnBoxOnPallet,
                       public ::testing::WithParamInterface<std::pair<std::string, int>> {};

TEST_P(CheckPathCases, ReachableEverywhereAndTheBoxItselfIsNeverHit) {
  const auto& [file, poses] = GetParam();
  EXPECT_TRUE(onTheBox({{"center_m", {0.04, -0.03 - 0.145, 0.144 + 0.25}}, {"size_m", 0.0032}}))
      << "the rim";
  EXPECT_FALSE(onTheBox({{"center_m", {0.04, -0.03, 0.144 + 0.12}}, {"size_m", 0.0032}}))
      << "the middle of the box";
  const nlohmann::json source = check(file, "map: source\nexamples: 100000\n");
  EXPECT_EQ(source["poses"], poses);
  EXPECT_EQ(source["unreachable"], 0);
  EXPECT_EQ(source["self_colliding"], 0);
  EXPECT_EQ(source["joint_jumps"], 0);
  std::set<std::size_t> hit;
  std::set<std::vector<double>> voxels;
  for (const auto& p : source["first_colliding"]) {
    hit.insert(p["index"].get<std::size_t>());
    voxels.insert(p["state"]["voxel"]["center_m"].get<std::vector<double>>());
    EXPECT_FALSE(onTheBox(p["state"]["voxel"]))
        << "pose " << p["index"] << " hits the box: " << p["state"].dump();
  }
  EXPECT_EQ(hit.size(), source["colliding"].get<std::size_t>());
  // Each pose reports the first voxel found, so one hitting an outlier and the box would show
  // only the outlier: clear the voxels found and check again until the path is free.
  octomap::OcTree cleared(*map_);
  nlohmann::json again = source;
  for (int round = 0; round < 10 && again["colliding"] != 0; ++round) {
    for (const auto& p : again["first_colliding"]) {
      const auto c = p["state"]["voxel"]["center_m"].get<std::vector<double>>();
      EXPECT_FALSE(onTheBox(p["state"]["voxel"])) << "round " << round << ": " << p.dump();
      cleared.setNodeValue(octomap::point3d(static_cast<float>(c[0]), static_cast<float>(c[1]),
                                            static_cast<float>(c[2])),
                           cleared.getClampingThresMinLog());
    }
    cleared.updateInnerOccupancy();
    again = check(file, "map: source\nexamples: 100000\n", &cleared);
  }
  EXPECT_EQ(again["colliding"], 0) << "still colliding after clearing outliers";
  std::cout << file << ": " << source["colliding"] << " of " << poses
            << " poses hit the source map, at " << voxels.size()
            << " distinct voxels, none on the box\n";

  const nlohmann::json multimap = check(file, "map: multimap\nexamples: 100000\n");
  EXPECT_EQ(multimap["unreachable"], 0);
  std::set<std::size_t> multimap_hit;
  for (const auto& p : multimap["first_colliding"])
    multimap_hit.insert(p["index"].get<std::size_t>());
  for (const std::size_t i : hit) EXPECT_EQ(multimap_hit.count(i), 1u) << "pose " << i;
  std::cout << file << ": " << multimap["colliding"] << " of " << poses
            << " poses hit Multimap 1\n";

  // What config/README.md ("What the default run reports") states about these checks.
  const test::Doc configs("config/README.md");
  if (file == "case1_edge_world.yaml") {
    const std::string full = "map .* ([0-9]+) of ([0-9]+) collide, all with stray voxels";
    configs.expect(full, source["colliding"]);
    configs.expect(full, poses, 2);
    const std::string mm = "there ([0-9]+) of ([0-9]+) poses collide with Multimap 1";
    configs.expect(mm, multimap["colliding"]);
    configs.expect(mm, poses, 2);
  } else {
    const std::string two =
        "Case 2 \\(into the box\\): ([0-9]+) poses reachable, ([0-9]+) hit one "
        "outlier voxel inside the box in the source map";
    configs.expect(two, poses);
    configs.expect(two, source["colliding"], 2);
    EXPECT_EQ(voxels.size(), 1u) << "config/README.md says one voxel";
  }
}

INSTANTIATE_TEST_SUITE_P(BoxOnPallet, CheckPathCases,
                         ::testing::Values(std::make_pair("case1_edge_world.yaml", 341),
                                           std::make_pair("case2_into_box_world.yaml", 241)),
                         [](const auto& info) {
                           return std::string(info.index == 0 ? "Case1Edge" : "Case2IntoBox");
                         });

TEST_F(CheckPathOnBoxOnPallet, BadConfigIsNamed) {
  Registry registry;
  registerAllStages(registry);
  // The robot must exist when the config is read (preflight): the shipped one.
  const std::string robot = "robot: " + kArm.string() + "\n";
  EXPECT_NE(test::configErrorOf(registry, "plan.check_path", "step: 0\n" + robot).find("step"),
            std::string::npos);
  EXPECT_NE(test::configErrorOf(registry, "plan.check_path", "map: source\n").find("robot"),
            std::string::npos);
  EXPECT_NE(test::configErrorOf(registry, "plan.check_path", robot + "home: [0, x]\n").find("home"),
            std::string::npos);
  const std::string orientation = test::configErrorOf(
      registry, "plan.check_path", robot + "tool_orientation: [0, 1 deg, 0]\nheading: 1 deg\n");
  EXPECT_NE(orientation.find("tool_orientation"), std::string::npos) << orientation;
  EXPECT_NE(
      test::configErrorOf(registry, "plan.check_path", robot + "tool_orientation: [0, 0, 0, 0]\n")
          .find("the quaternion is zero"),
      std::string::npos);
  EXPECT_NE(test::configErrorOf(registry, "plan.check_path",
                                robot + "tool_orientation: [180 deg, 0, 0]\nheading: 1 deg\n")
                .find("replaces heading and tilt"),
            std::string::npos);
}

}  // namespace
}  // namespace cellmap
