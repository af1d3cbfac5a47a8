// Part localization on the shipped simulated recording: from a start 20 mm and 10 degrees off the
// truth, localize.icp finds the box within 0.5 mm and 0.1 degrees of ground_truth.yaml, carries
// the part-frame process path into the world with that pose, and the Multimap is built around it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <iostream>
#include <random>

#include "pipeline/process_path_io.hpp"
#include "pipeline/runner.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/all_stages.hpp"
#include "stages/localization/stage/localization_stages.hpp"
#include "tests/support/stage_harness.hpp"
#include "tests/support/test_support.hpp"
#include "tools/simulator/simulate.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kDataset = test::sourceDir() / "datasets" / "box_on_pallet";

Pose truth() { return YamlNode::loadFile(kDataset / "ground_truth.yaml")["T_world_part"].asPose(); }

/// The truth moved by 20 mm and turned by 10 degrees (about a tilted axis through the part).
Pose offStart() {
  Pose delta = Pose::Identity();
  delta.linear() =
      Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d(0.3, -0.2, 1.0).normalized())
          .toRotationMatrix();
  delta.translation() = 0.020 * Eigen::Vector3d(0.6, -0.8, 0.0);
  return Pose(truth() * delta);
}

std::string pipeline(const fs::path& nominal, const std::string& extra = "") {
  return "dataset: " + kDataset.string() + "\noutput: out\nstages:\n" +
         "  - stage: profiles.load\n"
         "  - stage: profiles.path\n"
         "  - stage: localize.icp\n"
         "    nominal: " +
         nominal.string() + "\n" + extra;
}

TEST(LocalizeOnBoxOnPallet, FindsThePartFrom20mmAnd10degOff) {
  test::TempDir dir;
  const Pose start = offStart();
  ASSERT_NEAR(translationDistance(start, truth()), 0.020, 1e-9);
  ASSERT_NEAR(rotationAngle(start, truth()) * 180.0 / M_PI, 10.0, 1e-9);
  writePartPose(start, dir / "start.yaml");
  test::writeFile(dir / "pipe.yaml", pipeline(dir / "start.yaml",
                                              "  - stage: map.octomap\n    resolution: 8 mm\n"
                                              "  - stage: multimap.build\n"));
  Registry registry;
  registerAllStages(registry);
  Plan plan = loadPlan(registry, dir / "pipe.yaml");
  const auto result = runPlan(plan, RunOptions{false});

  const Pose found = YamlNode::loadFile(dir / "out" / "part_pose.yaml")["T_world_part"].asPose();
  EXPECT_TRUE(test::poseNear(found, truth(), 0.0005, 0.1 * M_PI / 180.0));
  const auto& stats = result.report["stages"][2]["stats"];
  EXPECT_TRUE(stats["accepted"].get<bool>());
  EXPECT_LT(stats["error_vs_ground_truth_m"].get<double>(), 0.0005);

  // The part-frame path, carried into the world by the found pose.
  const ProcessPath part = readProcessPath(kDataset / "process_path.yaml");
  const ProcessPath world = readProcessPath(dir / "out" / "path_world.yaml");
  ASSERT_EQ(world.waypoints.size(), part.waypoints.size());
  EXPECT_EQ(world.frame, ProcessPath::Frame::World);
  for (std::size_t i = 0; i < part.waypoints.size(); ++i) {
    EXPECT_LT((world.waypoints[i].position - found * part.waypoints[i].position).norm(), 1e-6);
    EXPECT_DOUBLE_EQ(world.waypoints[i].tolerance_m, part.waypoints[i].tolerance_m);
  }
  // ... which multimap.build accepted (it refuses part-frame paths).
  EXPECT_EQ(result.report["stages"][4]["status"], "ok");
}

TEST(LocalizeOnBoxOnPallet, AWrongStartStopsThePipelineWithTheReason) {
  test::TempDir dir;
  Pose far = truth();
  far.translation() += Eigen::Vector3d(0.0, 0.0, 0.6);  // 60 cm above the box: nothing there
  writePartPose(far, dir / "start.yaml");
  test::writeFile(dir / "pipe.yaml", pipeline(dir / "start.yaml"));
  Registry registry;
  registerAllStages(registry);
  Plan plan = loadPlan(registry, dir / "pipe.yaml");
  try {
    (void)runPlan(plan, RunOptions{false});
    FAIL() << "expected the gate to stop the pipeline";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("localize.icp"));
    EXPECT_THAT(e.what(), ::testing::AnyOf(HasSubstr("not found reliably"),
                                           HasSubstr("scan points lie within")));
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "part_pose.yaml"));
}

/// The contract both fine-alignment stages keep: the same keys, the same start, the same outputs
/// and report, the same bound.
class LocalizeStage : public ::testing::TestWithParam<std::string> {};

TEST_P(LocalizeStage, FindsTheBoxFromTheOffStartAndReportsTheResult) {
  test::TempDir dir;
  writePartPose(offStart(), dir / "start.yaml");
  std::string yaml = pipeline(dir / "start.yaml");
  yaml.replace(yaml.find("localize.icp"), 12, GetParam());
  test::writeFile(dir / "pipe.yaml", yaml);
  Registry registry;
  registerAllStages(registry);
  Plan plan = loadPlan(registry, dir / "pipe.yaml");
  const auto result = runPlan(plan, RunOptions{false});
  const Pose found = YamlNode::loadFile(dir / "out" / "part_pose.yaml")["T_world_part"].asPose();
  EXPECT_TRUE(test::poseNear(found, truth(), 0.0005, 0.1 * M_PI / 180.0))
      << translationDistance(found, truth()) * 1e3 << " mm, "
      << rotationAngle(found, truth()) * 180.0 / M_PI << " deg";
  const auto& stats = result.report["stages"][2]["stats"];
  EXPECT_EQ(stats["initial"], "nominal");
  EXPECT_FALSE(stats["ambiguous"].get<bool>());
  EXPECT_FALSE(stats.contains("global"));
  for (const char* key : {"converged", "iterations", "fitness", "inlier_rmse_m", "overlap",
                          "T_world_part", "T_world_part_initial", "accepted"})
    EXPECT_TRUE(stats.contains(key)) << key;
  EXPECT_GT(stats["fitness"].get<double>(), 0.5);
  EXPECT_LT(stats["inlier_rmse_m"].get<double>(), 0.0005);
  EXPECT_TRUE(fs::exists(dir / "out" / "path_world.yaml"));
}

TEST_P(LocalizeStage, BadKeysAreNamedInTheStagesTerms) {
  Registry registry;
  registerAllStages(registry);
  const auto error = [&](const std::string& yaml) {
    return test::configErrorOf(registry, GetParam(), yaml);
  };
  EXPECT_THAT(error("initial: somewhere"), HasSubstr("initial"));
  EXPECT_THAT(error("global_search_box: [0, 0, 0, 1 m, 1 m]"), HasSubstr("global_search_box"));
  EXPECT_THAT(error("global_search_box: [0, 0, 0, 1 m, -1 m, 1 m]"),
              HasSubstr("global_search_box"));
  EXPECT_THAT(error("global_voxel: 0 mm"), HasSubstr("global_voxel"));
  EXPECT_THAT(error("global_runs: 0"), HasSubstr("global_runs"));
  EXPECT_THAT(error("plane_distance: 0 mm"), HasSubstr("plane_distance"));
  EXPECT_THAT(error("plane_max_angle: 100 deg"), HasSubstr("plane_max_angle"));
  EXPECT_THAT(error("level_voxels: [8 mm, 4 mm]"), HasSubstr("level_correspondences"));
  EXPECT_THAT(error("convergence_translation: 0 mm"), HasSubstr("convergence_translation"));
  EXPECT_THAT(error("convergence_rotation: -1 deg"), HasSubstr("convergence_rotation"));
  EXPECT_THAT(error("fill_openings: maybe"), HasSubstr("fill_openings"));
  EXPECT_EQ(error("initial: global\nglobal_search_box: [-1 m, -1 m, 0, 1 m, 1 m, 1 m]"),
            "no error");
}

TEST(LocalizeConfig, ConvergenceAndFillKeysReachTheAlgorithms) {
  const test::TempDir dir;
  const auto file = test::writeFile(
      dir.path() / "keys.yaml",
      "convergence_translation: 0.01 mm\nconvergence_rotation: 0.01 deg\nfill_openings: true\n");
  const ConfigSource source(file.string());
  ConfigReader reader(YamlNode::loadFile(file.string()), source, "", "", dir.path());
  const auto config = readConfig<LocalizeIcpConfig>(reader);
  EXPECT_DOUBLE_EQ(config.icp.convergence_translation_m, 1e-5);
  EXPECT_NEAR(config.icp.convergence_rotation_rad, 0.01 * M_PI / 180.0, 1e-15);
  EXPECT_TRUE(config.fill_openings);
  const LocalizeIcpConfig defaults;
  EXPECT_FALSE(defaults.fill_openings);
}

INSTANTIATE_TEST_SUITE_P(Both, LocalizeStage, ::testing::Values("localize.icp", "localize.gicp"),
                         [](const auto& info) {
                           return info.param == "localize.icp" ? "Icp" : "Gicp";
                         });

/// The shipped scene with the box at T_world_box, as a scene file in `dir` whose meshes are the
/// shipped ones. The passes stay where they are (centred where the box was); the nominal pose
/// stays the shipped one, unrelated to T_world_box.
fs::path sceneWithBoxAt(const fs::path& dir, const Pose& T_world_box, unsigned seed) {
  const fs::path shipped = kDataset / "scene";
  YAML::Node scene = YAML::LoadFile((shipped / "scene.yaml").string());
  for (auto mesh : scene["meshes"])
    mesh.second["file"] = (shipped / mesh.second["file"].as<std::string>()).string();
  YAML::Emitter pose;
  pose << YAML::Flow;
  emitPose(pose, T_world_box);
  scene["meshes"]["box"]["T_world_box"] = YAML::Load(pose.c_str());
  scene["part"]["process_path"] = (shipped / "process_path.yaml").string();
  scene["seed"] = seed;
  YAML::Emitter out;
  out << scene;
  test::writeFile(dir / "scene.yaml", out.c_str());
  return dir / "scene.yaml";
}

// initial: global: no prior on the pose. The box is placed at random on the pallet (any turn about
// z, within +-12 cm and +-5 cm of the shipped position, where the passes see it), scanned by the
// simulator, and found by the FPFH / sample-consensus search and ICP. The search looks at the
// space above the pallet, as a user who knows the cell would set it up. (The dataset's nominal
// pose, which would only break a tie between equally good fits, is the shipped one and unrelated
// to the placement.)
TEST(LocalizeOnBoxOnPallet, GlobalFindsTheBoxOnNineOfTenRandomPlacements) {
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI), dx(-0.12, 0.12), dy(-0.05, 0.05);
  int hits = 0;
  for (int placement = 0; placement < 10; ++placement) {
    test::TempDir dir;
    Pose T_truth = truth();
    T_truth.linear() = Eigen::AngleAxisd(yaw(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T_truth.translation() += Eigen::Vector3d(dx(rng), dy(rng), 0.0);
    (void)sim::simulate(sceneWithBoxAt(dir.path(), T_truth, test::kSeed + placement), dir / "data");
    test::writeFile(dir / "pipe.yaml",
                    "dataset: " + (dir / "data").string() +
                        "\noutput: out\nstages:\n"
                        "  - stage: profiles.load\n"
                        "  - stage: localize.icp\n"
                        "    initial: global\n"
                        "    global_search_box: [-0.6 m, -0.4 m, 0.15 m, 0.6 m, 0.4 m, 0.6 m]\n"

                        "    transform_path: false\n"
                        "    on_failure: warn\n");
    Registry registry;
    registerAllStages(registry);
    Plan plan = loadPlan(registry, dir / "pipe.yaml");
    const auto result = runPlan(plan, RunOptions{false});
    const Pose found = YamlNode::loadFile(dir / "out" / "part_pose.yaml")["T_world_part"].asPose();
    const bool hit = test::poseNear(found, T_truth, 0.0005, 0.1 * M_PI / 180.0);
    hits += hit ? 1 : 0;
    const auto& stats = result.report["stages"][1]["stats"];
    const auto& initial = stats["T_world_part_initial"];
    const Pose coarse = makePose(
        Eigen::Vector3d(initial["position"][0], initial["position"][1], initial["position"][2]),
        Eigen::Vector4d(initial["orientation"][0], initial["orientation"][1],
                        initial["orientation"][2], initial["orientation"][3]));
    std::cout << "placement " << placement << ": error "
              << translationDistance(found, T_truth) * 1e3 << " mm, "
              << rotationAngle(found, T_truth) * 180.0 / M_PI << " deg (search "
              << translationDistance(coarse, T_truth) * 1e3 << " mm, "
              << rotationAngle(coarse, T_truth) * 180.0 / M_PI << " deg); search fitness "
              << stats["global"]["fitness"] << ", " << stats["global"]["hypotheses"].size()
              << " distinct poses" << (stats["ambiguous"].get<bool>() ? " (ambiguous)" : "") << ", "
              << stats["global"]["seconds"] << " s; ICP " << stats["seconds"] << " s"
              << (hit ? "" : "  MISS") << "\n";
  }
  std::cout << hits << " of 10 placements within 0.5 mm and 0.1 deg\n";
  EXPECT_GE(hits, 9);
}

}  // namespace
}  // namespace cellmap
