// map.octomap through the framework.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "stages/mapping/mapping_stages.hpp"
#include "tests/support/stage_harness.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;

Registry registry() {
  Registry r;
  registerMappingStages(r);
  return r;
}

TEST(OctomapStage, BuildsTheTreeWithTheConfiguredResolution) {
  SensorCloud c;
  c.passes = {"p"};
  c.profiles.resize(1);
  c.profiles[0].T_world_sensor.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  for (int i = -10; i <= 10; ++i) c.push(Eigen::Vector3f(0.01f * i, 0.0f, 0.0f), 0);
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", c);
  const auto run = test::runStage(registry(), "map.octomap", "resolution: 10 mm", a, dir.path());
  const auto& tree = a.get<octomap::OcTree>("octree");
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.01);
  EXPECT_EQ(run.stats["points_inserted"], 21);
  EXPECT_EQ(run.stats["octree"]["nodes"].get<std::size_t>(), tree.size());
  const auto* hit = tree.search(0.0, 0.0, 0.0);
  ASSERT_NE(hit, nullptr);
  EXPECT_TRUE(tree.isNodeOccupied(hit));
  const auto* air = tree.search(0.0, 0.0, 0.25);
  ASSERT_NE(air, nullptr);
  EXPECT_FALSE(tree.isNodeOccupied(air));
}

TEST(OctomapStage, ConfigErrorsNameTheKey) {
  const auto error = [](const std::string& yaml) {
    return test::configErrorOf(registry(), "map.octomap", yaml);
  };
  EXPECT_THAT(error("resolution: 0"),
              HasSubstr("(map.octomap).resolution: must be > 0 mm, got 0 (stage.yaml:1)"));
  EXPECT_THAT(error("prob_hit: 0.3"), HasSubstr("prob_hit: must be (0.5, 1), got 0.3"));
  EXPECT_THAT(error("resolution: 3.2 mm\nclamping_min: 0.9\nclamping_max: 0.8"),
              HasSubstr("clamping"));
  EXPECT_THAT(error("resolutoin: 3 mm"), HasSubstr("resolutoin: unknown key"));
}

TEST(OctomapStage, CloudBeyondTheKeyRangeIsAnErrorNotAClippedMap) {
  SensorCloud c;
  c.passes = {"p"};
  c.profiles.resize(1);
  c.push(Eigen::Vector3f(0.0f, 0.0f, 0.0f), 0);
  c.push(Eigen::Vector3f(120.0f, 0.0f, 0.0f), 0);  // beyond +-104.9 m at 3.2 mm
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", c);
  try {
    (void)test::runStage(registry(), "map.octomap", "resolution: 3.2 mm", a, dir.path());
    FAIL() << "expected an error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("resolution: the cloud and its sensor origins reach 120 m"));
    EXPECT_THAT(e.what(), HasSubstr("at least 3.6622 mm"));
  }
  EXPECT_NO_THROW(
      (void)test::runStage(registry(), "map.octomap", "resolution: 4 mm", a, dir.path()));
}

TEST(OctomapStage, WarnsWhenRaysAreCutOrNothingIsOccupied) {
  SensorCloud c;
  c.passes = {"p"};
  c.profiles.resize(1);
  c.profiles[0].T_world_sensor.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  for (int i = -10; i <= 10; ++i) c.push(Eigen::Vector3f(0.01f * i, 0.0f, 0.0f), 0);
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", c);
  const auto run =
      test::runStage(registry(), "map.octomap", "resolution: 10 mm\nmax_range: 0.2", a, dir.path());
  ASSERT_EQ(run.warnings.size(), 2u);
  EXPECT_THAT(run.warnings[0], HasSubstr("21 of 21 points lie beyond max_range"));
  EXPECT_THAT(run.warnings[1], HasSubstr("no voxel is occupied"));
}

TEST(OctomapStage, RefusesAnEmptyCloud) {
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", SensorCloud{});
  EXPECT_THROW((void)test::runStage(registry(), "map.octomap", "", a, dir.path()), InputError);
}

}  // namespace
}  // namespace cellmap
