// map.octomap through the framework.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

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

/// One profile seen from (0, 0, 0.5): 21 points along x on the plane z = 0.
SensorCloud lineProfile() {
  SensorCloud c;
  c.passes = {"p"};
  c.profiles.resize(1);
  c.profiles[0].T_world_sensor.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  for (int i = -10; i <= 10; ++i) c.push(Eigen::Vector3f(0.01f * i, 0.0f, 0.0f), 0);
  return c;
}

TEST(OctomapStage, BuildsTheTreeWithTheConfiguredResolution) {
  SensorCloud c = lineProfile();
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
  EXPECT_THAT(
      error("resolution: 0"),
      HasSubstr("(map.octomap).resolution: must be [0.001, 100000] mm, got 0 (stage.yaml:1)"));
  // The octree reader's bounds: a map cellmap writes, it can read back.
  EXPECT_THAT(error("resolution: 1 km"), HasSubstr("(map.octomap).resolution: must be [0.001"));
  EXPECT_THAT(error("prob_hit: 0.3"), HasSubstr("prob_hit: must be (0.5, 1), got 0.3"));
  EXPECT_THAT(error("resolution: 3.2 mm\nclamping_min: 0.9\nclamping_max: 0.8"),
              HasSubstr("clamping"));
  EXPECT_THAT(error("resolutoin: 3 mm"), HasSubstr("resolutoin: unknown key"));
  EXPECT_THAT(error("method: fast"), HasSubstr("(map.octomap).method"));
  EXPECT_THAT(error("method: fast"), HasSubstr("parallel"));
  EXPECT_THAT(error("threads: -2"), HasSubstr("(map.octomap).threads: must be [0, 1024]"));
  EXPECT_THAT(error("threads: 2000000000"), HasSubstr("(map.octomap).threads: must be [0, 1024]"));
  EXPECT_THAT(error("threads: 1.5"), HasSubstr("(map.octomap).threads"));
  EXPECT_EQ(error("method: stock\nthreads: 2"), "no error");
}

TEST(OctomapStage, BothMethodsBuildTheSameTree) {
  SensorCloud c;
  c.passes = {"p"};
  for (int k = 0; k < 12; ++k) {
    ProfileInfo info;
    info.T_world_sensor.translation() = Eigen::Vector3d(0.01 * k, 0.0, 0.5);
    c.profiles.push_back(info);
    for (int i = -10; i <= 10; ++i)
      c.push(Eigen::Vector3f(0.01f * i, 0.003f * k, 0.0f), static_cast<std::uint32_t>(k));
  }
  test::TempDir dir;
  std::string bytes[2];
  int n = 0;
  for (const char* yaml : {"resolution: 10 mm\nmethod: stock", "resolution: 10 mm\nthreads: 2"}) {
    Artifacts a;
    a.put("cloud", c);
    const auto run = test::runStage(registry(), "map.octomap", yaml, a, dir.path());
    std::ostringstream out;
    a.get<octomap::OcTree>("octree").write(out);
    bytes[n++] = out.str();
  }
  EXPECT_EQ(bytes[0], bytes[1]);
}

TEST(EndpointsStage, MarksThePointsAndNothingFree) {
  SensorCloud c = lineProfile();
  c.profiles.push_back(c.profiles[0]);  // a second profile, without points
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", c);
  const auto run = test::runStage(registry(), "map.endpoints", "resolution: 10 mm", a, dir.path());
  const auto& tree = a.get<octomap::OcTree>("octree");
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.01);
  EXPECT_EQ(run.stats["points_inserted"], 21);
  EXPECT_EQ(run.stats["profiles_empty"], 1);
  EXPECT_EQ(run.stats["octree"]["free_leaves"], 0);
  EXPECT_GE(run.stats["octree"]["occupied_leaves"].get<int>(), 1);
  for (const auto& p : c.points) {
    const auto* hit = tree.search(p.x(), p.y(), p.z());
    ASSERT_NE(hit, nullptr);
    EXPECT_TRUE(tree.isNodeOccupied(hit));
  }
  EXPECT_EQ(tree.search(0.0, 0.0, 0.25), nullptr);  // unknown, not free
  EXPECT_TRUE(run.warnings.empty());
}

TEST(EndpointsStage, ConfigErrorsNameTheKey) {
  const auto error = [](const std::string& yaml) {
    return test::configErrorOf(registry(), "map.endpoints", yaml);
  };
  EXPECT_THAT(error("resolution: -1 mm"),
              HasSubstr("(map.endpoints).resolution: must be [0.001, 100000] mm"));
  // Keys of ray casting have no meaning here: unknown, not ignored.
  EXPECT_THAT(error("prob_miss: 0.4"), HasSubstr("(map.endpoints).prob_miss: unknown key"));
  EXPECT_THAT(error("threads: 2"), HasSubstr("threads: unknown key"));
  EXPECT_THAT(error("prob_hit: 1.5"), HasSubstr("prob_hit: must be (0.5, 1)"));
  EXPECT_THAT(error("clamping_max: 0.8\noccupancy_threshold: 0.9"),
              HasSubstr("occupancy_threshold: must be in (0, clamping_max)"));
  EXPECT_EQ(error("max_range: 2 m\nprune: false"), "no error");
}

TEST(EndpointsStage, RefusesAnEmptyCloudAndWarnsOnFarPoints) {
  test::TempDir dir;
  Artifacts empty;
  empty.put("cloud", SensorCloud{});
  EXPECT_THROW((void)test::runStage(registry(), "map.endpoints", "", empty, dir.path()),
               InputError);
  SensorCloud c = lineProfile();
  Artifacts a;
  a.put("cloud", c);
  const auto run = test::runStage(registry(), "map.endpoints",
                                  "resolution: 10 mm\nmax_range: 0.2 m", a, dir.path());
  ASSERT_EQ(run.warnings.size(), 2u);
  EXPECT_THAT(run.warnings[0],
              HasSubstr("21 of 21 points lie beyond max_range: they were not marked"));
  EXPECT_THAT(run.warnings[1], HasSubstr("no voxel is occupied"));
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
  SensorCloud c = lineProfile();
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", c);
  const auto run = test::runStage(registry(), "map.octomap", "resolution: 10 mm\nmax_range: 0.2 m",
                                  a, dir.path());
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
