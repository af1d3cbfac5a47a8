// Part localization on the shipped simulated recording: from a start 20 mm and 10 degrees off the
// truth, localize.icp finds the box within 0.5 mm and 0.1 degrees of ground_truth.yaml, carries
// the part-frame process path into the world with that pose, and the Multimap is built around it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "pipeline/process_path_io.hpp"
#include "pipeline/runner.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/all_stages.hpp"
#include "stages/localization/stage/localization_stages.hpp"
#include "tests/support/test_support.hpp"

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

}  // namespace
}  // namespace cellmap
