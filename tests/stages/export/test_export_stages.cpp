// export.cloud and export.octree through the framework: files named in the config, written where
// the runner stages them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "stages/export/export_stages.hpp"
#include "stages/mapping/mapping_stages.hpp"
#include "stages/mapping/octree_io.hpp"
#include "tests/support/stage_harness.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

Registry registry() {
  Registry r;
  registerExportStages(r);
  return r;
}

std::string configError(const std::string& name, const std::string& yaml) {
  return test::configErrorOf(registry(), name, yaml);
}

TEST(ExportStages, WriteEveryNamedFile) {
  SensorCloud c;
  c.passes = {"p"};
  c.profiles.resize(1);
  for (int i = 0; i < 5; ++i) c.push(Eigen::Vector3f(0.1f * i, 0, 0), 0);
  auto tree = std::make_shared<octomap::OcTree>(0.05);
  tree->updateNode(0.1, 0.1, 0.1, true);
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", c);
  a.put("octree", tree);
  const auto clouds =
      test::runStage(registry(), "export.cloud", "files: [a.pcd, b.ply]", a, dir.path());
  const auto maps = test::runStage(registry(), "export.octree", "", a, dir.path());
  ASSERT_EQ(clouds.files.size(), 2u);
  ASSERT_EQ(maps.files.size(), 2u);
  for (const auto& f : clouds.files) EXPECT_TRUE(fs::exists(f)) << f;
  EXPECT_EQ(maps.files[0].filename(), "map.bt");
  EXPECT_EQ(readOctree(maps.files[0])->size(), tree->size());
  EXPECT_EQ(readOctree(maps.files[1])->size(), tree->size());
}

TEST(ExportStages, FileNamesAreCheckedBeforeAnythingRuns) {
  EXPECT_THAT(
      configError("export.cloud", "files: [cloud.las]"),
      HasSubstr("(export.cloud).files: 'cloud.las' must end in one of .pcd, .ply (stage.yaml:1)"));
  EXPECT_THAT(configError("export.octree", "files: [map.pcd]"),
              HasSubstr("must end in one of .bt, .ot"));
  EXPECT_THAT(configError("export.octree", "files: [../map.bt]"),
              HasSubstr("inside the output folder"));
  EXPECT_THAT(configError("export.octree", "files: [/tmp/map.bt]"),
              HasSubstr("inside the output folder"));
  EXPECT_THAT(configError("export.octree", "files: []"), HasSubstr("at least one file"));
}

TEST(ExportStages, RefuseToWriteAnEmptyCloud) {
  test::TempDir dir;
  Artifacts a;
  a.put("cloud", SensorCloud{});
  EXPECT_THROW((void)test::runStage(registry(), "export.cloud", "", a, dir.path()), InputError);
}

}  // namespace
}  // namespace cellmap
