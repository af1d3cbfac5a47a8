// filter.crop_box and filter.voxel_grid through the framework.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "stages/filtering/filtering_stages.hpp"
#include "tests/support/stage_harness.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;

Registry registry() {
  Registry r;
  registerFilteringStages(r);
  return r;
}

/// A 10 x 10 grid of points 1 mm apart at z = 0, from two profiles with different origins.
SensorCloud grid() {
  SensorCloud c;
  c.passes = {"p"};
  c.profiles.resize(2);
  c.profiles[1].T_world_sensor.translation() = Eigen::Vector3d(0, 0, 1);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      c.push(Eigen::Vector3f(0.001f * i + 0.0005f, 0.001f * j + 0.0005f, 0.0f), i < 5 ? 0u : 1u);
  return c;
}

std::string configError(const std::string& name, const std::string& yaml) {
  return test::configErrorOf(registry(), name, yaml);
}

TEST(CropBoxStage, KeepsTheInsideWithItsRays) {
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", grid());
  const auto run = test::runStage(registry(), "filter.crop_box",
                                  "min: [0, 0, -1 mm]\nmax: [4.9 mm, 10 mm, 1 mm]", a, dir.path());
  const auto& out = a.get<SensorCloud>("cloud");
  EXPECT_EQ(out.size(), 50u);
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out.profile[i], 0u);
  EXPECT_EQ(run.stats["points_removed"], 50);
  EXPECT_DOUBLE_EQ(run.config["max"][0].get<double>(), 0.0049);
}

TEST(CropBoxStage, WarnsWhenNothingIsLeft) {
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", grid());
  const auto run = test::runStage(registry(), "filter.crop_box",
                                  "min: [1 m, 1 m, 1 m]\nmax: [2 m, 2 m, 2 m]", a, dir.path());
  EXPECT_TRUE(a.get<SensorCloud>("cloud").empty());
  ASSERT_EQ(run.warnings.size(), 1u);
}

TEST(CropBoxStage, InvertedBoxIsAConfigErrorAtTheKey) {
  EXPECT_THAT(configError("filter.crop_box", "min: [0, 0, 0]\nmax: [1 m, -1 m, 1 m]"),
              HasSubstr("stages[0] (filter.crop_box).min: must not exceed max on axis y"));
  EXPECT_THAT(configError("filter.crop_box", "min: [0, 0]"),
              HasSubstr("min: expected three lengths"));
}

TEST(VoxelGridStage, OnePointPerVoxelWithAnInputRay) {
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", grid());
  const auto run =
      test::runStage(registry(), "filter.voxel_grid", "leaf_size: 2 mm", a, dir.path());
  const auto& out = a.get<SensorCloud>("cloud");
  EXPECT_EQ(out.size(), 25u);
  EXPECT_EQ(run.stats["voxels_kept"], 25);
  for (std::size_t i = 1; i < out.size(); ++i) EXPECT_LE(out.profile[i - 1], out.profile[i]);
}

// README "Units": a leaf typed in m for mm (0.2 m for 0.2 mm) keeps a handful of points; say so.
TEST(VoxelGridStage, ALeafThatLeavesAHandfulOfPointsIsNamed) {
  test::TempDir dir;
  {
    Artifacts a;
    a.put("cloud", grid());  // 9 mm across
    const auto run =
        test::runStage(registry(), "filter.voxel_grid", "leaf_size: 5 mm", a, dir.path());
    ASSERT_EQ(run.warnings.size(), 1u);
    EXPECT_THAT(run.warnings[0], HasSubstr("leaf_size 5 mm is more than a quarter of the "
                                           "cloud's extent (9 mm)"));
  }
  {
    SensorCloud strip;  // 1 m x 0.2 m of points 1 mm apart
    strip.passes = {"p"};
    strip.profiles.resize(1);
    for (int i = 0; i < 1000; ++i)
      for (int j = 0; j < 200; ++j) strip.push(Eigen::Vector3f(0.001f * i, 0.001f * j, 0.5f), 0u);
    Artifacts a;
    a.put("cloud", std::move(strip));
    const auto run =
        test::runStage(registry(), "filter.voxel_grid", "leaf_size: 0.2 m", a, dir.path());
    ASSERT_EQ(run.warnings.size(), 1u);
    EXPECT_THAT(run.warnings[0], HasSubstr("kept under 1 % of the cloud (200000 points became"));
    EXPECT_THAT(run.warnings[0], HasSubstr("was 0.2 mm meant?"));
  }
  Artifacts a;
  a.put("cloud", grid());
  EXPECT_TRUE(test::runStage(registry(), "filter.voxel_grid", "leaf_size: 1 mm", a, dir.path())
                  .warnings.empty());
}

TEST(VoxelGridStage, BadLeafSizeNamesKeyAndRule) {
  EXPECT_THAT(
      configError("filter.voxel_grid", "leaf_size: -1 mm"),
      HasSubstr(
          "stages[0] (filter.voxel_grid).leaf_size: must be > 0 mm, got -1 mm (stage.yaml:1)"));
  EXPECT_THAT(configError("filter.voxel_grid", "leaf_size: 1 mm\nmin_points_per_voxel: 0"),
              HasSubstr("min_points_per_voxel: must be >= 1, got 0 (stage.yaml:2)"));
}

TEST(FilterStages, RefuseAnEmptyCloud) {
  test::TempDir dir;
  for (const char* name : {"filter.crop_box", "filter.voxel_grid"}) {
    Artifacts a;
    a.put("cloud", SensorCloud{});
    EXPECT_THROW((void)test::runStage(registry(), name, "", a, dir.path()), InputError) << name;
  }
}

}  // namespace
}  // namespace cellmap
