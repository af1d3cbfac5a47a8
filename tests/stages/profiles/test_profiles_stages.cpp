// profiles.load through the framework: its config, its artifacts, its report numbers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "stages/profiles/profiles_stages.hpp"
#include "tests/stages/profiles/tiny_dataset.hpp"
#include "tests/support/stage_harness.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;

Registry registry() {
  Registry r;
  registerProfilesStages(r);
  return r;
}

TEST(ProfilesLoadStage, ProducesTheCloudAndTheDataset) {
  test::TempDir dir;
  test::TinyDataset data;
  data.passes.push_back(test::TinyPass{});
  data.passes.back().name = "pass_1";
  data.passes[0].point = [](int r, int c) {
    return c == 0 ? Eigen::Vector4f(NAN, NAN, NAN, 0)
                  : Eigen::Vector4f(0.01f * c, 0, 0.2f + 0.001f * r, 1);
  };
  (void)data.write(dir.path() / "ds");
  Artifacts artifacts;
  const auto run =
      test::runStage(registry(), "profiles.load", "", artifacts, dir / "work", dir / "ds");
  const auto& cloud = artifacts.get<SensorCloud>("cloud");
  // 2 passes x 5 profiles x 4 points, of which pass_0's first column is NaN.
  EXPECT_EQ(cloud.size(), 40u - 5u);
  EXPECT_EQ(cloud.passes, (std::vector<std::string>{"pass_0", "pass_1"}));
  EXPECT_EQ(artifacts.get<Dataset>("dataset").passes.size(), 2u);
  EXPECT_EQ(run.stats["points_dropped_no_return"], 5);
  EXPECT_EQ(run.stats["passes"][0]["points_kept"], 15);
  EXPECT_EQ(run.stats["passes"][1]["points_kept"], 20);
  // Every point is where its profile's true sensor pose puts it.
  const auto& info = cloud.profiles[cloud.profile[0]];
  EXPECT_TRUE(test::poseNear(info.T_world_sensor, data.sensorPose(info.stamp), 1e-9, 1e-9));
}

TEST(ProfilesLoadStage, LoadsOnlyTheNamedPasses) {
  test::TempDir dir;
  test::TinyDataset data;
  data.passes.push_back(test::TinyPass{});
  data.passes.back().name = "pass_1";
  (void)data.write(dir.path() / "ds");
  Artifacts artifacts;
  (void)test::runStage(registry(), "profiles.load", "passes: [pass_1]", artifacts, dir / "work",
                       dir / "ds");
  EXPECT_EQ(artifacts.get<SensorCloud>("cloud").passes, std::vector<std::string>{"pass_1"});
  EXPECT_THROW((void)test::runStage(registry(), "profiles.load", "passes: [pass_9]", artifacts,
                                    dir / "work", dir / "ds"),
               Error);
}

TEST(ProfilesLoadStage, WithoutADatasetSaysWhatToAdd) {
  Artifacts artifacts;
  test::TempDir dir;
  try {
    (void)test::runStage(registry(), "profiles.load", "", artifacts, dir / "work");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("dataset: <folder>"));
  }
}

TEST(ProfilesLoadStage, AllNaNDatasetIsAnErrorNotAnEmptyCloud) {
  test::TempDir dir;
  test::TinyDataset data;
  data.passes[0].point = [](int, int) { return Eigen::Vector4f(NAN, NAN, NAN, 0); };
  (void)data.write(dir.path() / "ds");
  Artifacts artifacts;
  try {
    (void)test::runStage(registry(), "profiles.load", "", artifacts, dir / "work", dir / "ds");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no valid point"));
    EXPECT_THAT(e.what(), HasSubstr("dataset.yaml"));
  }
}

TEST(ProfilesLoadStage, ImplausibleRaysKeptOrDroppedOnlyWithTheKeyAndReported) {
  test::TempDir dir;
  test::TinyDataset data;
  data.passes[0].point = [](int r, int c) {
    return Eigen::Vector4f(0.01f * c, 0, r == 2 ? -0.1f : 0.2f, 1);  // profile 2 behind
  };
  (void)data.write(dir.path() / "ds");
  Artifacts artifacts;
  EXPECT_TRUE(test::throwsWith<InputError>(
      [&] {
        (void)test::runStage(registry(), "profiles.load", "", artifacts, dir / "work", dir / "ds");
      },
      {"pass 'pass_0': 4 of 20 points", "profile 2, column 0"}));
  Artifacts after_drop;
  const auto dropped = test::runStage(registry(), "profiles.load", "implausible_rays: drop",
                                      after_drop, dir / "work", dir / "ds");
  EXPECT_EQ(after_drop.get<SensorCloud>("cloud").size(), 16u);
  EXPECT_EQ(dropped.stats["points_behind_sensor"], 4);
  EXPECT_EQ(dropped.stats["passes"][0]["points_behind_sensor"], 4);
  ASSERT_EQ(dropped.warnings.size(), 1u);
  EXPECT_THAT(dropped.warnings[0], HasSubstr("4 points behind their sensor"));
  EXPECT_THAT(dropped.warnings[0], HasSubstr("dropped (implausible_rays: drop)"));
  Artifacts after_keep;
  const auto kept =
      test::runStage(registry(), "profiles.load", "implausible_rays: keep\nrange: [0.1 m, 1 m]",
                     after_keep, dir / "work", dir / "ds");
  EXPECT_EQ(after_keep.get<SensorCloud>("cloud").size(), 20u);
  EXPECT_EQ(kept.stats["range_from"], "profiles.load range");
  EXPECT_THAT(kept.warnings.at(0), HasSubstr("kept (implausible_rays: keep)"));
}

TEST(ProfilesLoadStage, ConfigErrorsNameTheKey) {
  EXPECT_THAT(
      test::configErrorOf(registry(), "profiles.load", "keep_intensity: maybe"),
      HasSubstr("stages[0] (profiles.load).keep_intensity: expected true or false, got 'maybe' "
                "(stage.yaml:1)"));
  EXPECT_THROW((void)test::makeStage(registry(), "profiles.load", "pases: [a]"), ConfigError);
  EXPECT_THAT(test::configErrorOf(registry(), "profiles.load", "range: [1 m]"),
              HasSubstr("range: expected [min, max] with min < max"));
  EXPECT_THAT(test::configErrorOf(registry(), "profiles.load", "range: [1 m, 0.5 m]"),
              HasSubstr("range"));
  EXPECT_THAT(test::configErrorOf(registry(), "profiles.load", "implausible_rays: ignore"),
              HasSubstr("implausible_rays"));
}

}  // namespace
}  // namespace cellmap
