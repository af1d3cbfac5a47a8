// multimap.build and export.multimap through the framework.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "stages/mapping/octree_io.hpp"
#include "stages/multimap/guarantees.hpp"
#include "stages/multimap/stage/multimap_stages.hpp"
#include "tests/support/stage_harness.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

Registry registry() {
  Registry r;
  registerMultimapStages(r);
  return r;
}

/// A 1 m slab of occupied 10 mm voxels at z = 0 with free space above it.
std::shared_ptr<octomap::OcTree> slab() {
  auto tree = std::make_shared<octomap::OcTree>(0.01);
  for (double x = 0.005; x < 1.0; x += 0.01)
    for (double y = 0.005; y < 1.0; y += 0.01) {
      tree->updateNode(x, y, 0.005, true);
      tree->updateNode(x, y, 0.105, false);
    }
  tree->updateInnerOccupancy();
  return tree;
}

ProcessPath worldPath() {
  ProcessPath p;
  p.frame = ProcessPath::Frame::World;
  p.waypoints = {Waypoint{{0.2, 0.5, 0.05}, std::nullopt, 0.0},
                 Waypoint{{0.8, 0.5, 0.05}, std::nullopt, 0.002}};
  return p;
}

std::string configError(const std::string& name, const std::string& yaml) {
  return test::configErrorOf(registry(), name, yaml);
}

const char* kParams = "radii: [40 mm, 80 mm]\nmin_voxel: 20 mm\nmax_voxel: 160 mm\n";

TEST(MultimapBuildStage, CutsTheMapAroundThePathAndReportsTable1) {
  test::TempDir dir;
  Artifacts a;
  const auto source = slab();
  a.put("octree", source);
  a.put("path", worldPath());
  const auto run = test::runStage(registry(), "multimap.build", kParams, a, dir.path());
  const auto& m = a.get<multimap::Multimap>("multimap");
  EXPECT_LT(m.tree->size(), source->size());
  EXPECT_EQ(run.stats["multimap_nodes"].get<std::size_t>(), m.tree->size());
  EXPECT_EQ(run.stats["source_nodes"].get<std::size_t>(), source->size());
  EXPECT_EQ(run.stats["d_out"], m.plan.d_out);
  EXPECT_FALSE(run.stats["per_depth"].empty());
  const auto report = multimap::checkGuarantees(*source, *m.tree, m.areas, m.plan.d_out,
                                                multimap::AreaTest::Intersects);
  EXPECT_TRUE(report.ok(multimap::AreaTest::Intersects)) << report.summary();
  EXPECT_DOUBLE_EQ(run.config["radii"][1].get<double>(), 0.08);
}

TEST(MultimapBuildStage, APartFramePathNeedsLocalization) {
  test::TempDir dir;
  Artifacts a;
  a.put("octree", slab());
  ProcessPath p = worldPath();
  p.frame = ProcessPath::Frame::Part;
  a.put("path", p);
  try {
    (void)test::runStage(registry(), "multimap.build", kParams, a, dir.path());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("part frame"));
    EXPECT_THAT(e.what(), HasSubstr("localization"));
  }
}

TEST(MultimapBuildStage, ConfigErrorsNameKeyAndLine) {
  EXPECT_THAT(configError("multimap.build", "radii: [140 mm, 70 mm]"),
              HasSubstr("(multimap.build).radii: "));
  EXPECT_THAT(configError("multimap.build", "radii: [140 mm, 70 mm]"), HasSubstr("(stage.yaml:1)"));
  EXPECT_THAT(configError("multimap.build", "min_voxel: 300 mm\nmax_voxel: 40 mm"),
              HasSubstr("max_voxel"));
  EXPECT_THAT(configError("multimap.build", "radii: [70 mm]\nvoxels: [25 mm, 50 mm]"),
              HasSubstr("voxels: must give one voxel per radius (1), or none (stage.yaml:2)"));
  EXPECT_THAT(configError("multimap.build", "area_test: inside"),
              HasSubstr("area_test: expected one of intersects, center"));
  EXPECT_THAT(configError("multimap.build", "radii: [-1 mm]"),
              HasSubstr("radii: every element must be > 0 mm"));
}

TEST(ExportMultimapStage, WritesTheTreesAndTheStatistics) {
  test::TempDir dir;
  Artifacts a;
  a.put("octree", slab());
  a.put("path", worldPath());
  (void)test::runStage(registry(), "multimap.build", std::string(kParams) + "output: mm1\n", a,
                       dir.path());
  const auto run =
      test::runStage(registry(), "export.multimap", "input: mm1\nprefix: case1_m1", a, dir.path());
  ASSERT_EQ(run.files.size(), 3u);
  const auto& m = a.get<multimap::Multimap>("mm1");
  EXPECT_EQ(readOctree(dir / "case1_m1.bt")->size(), m.tree->size());
  EXPECT_EQ(readOctree(dir / "case1_m1.ot")->size(), m.tree->size());
  const auto stats = nlohmann::json::parse(test::readFile(dir / "case1_m1_stats.json"));
  EXPECT_EQ(stats["multimap_nodes"].get<std::size_t>(), m.tree->size());
  EXPECT_THAT(configError("export.multimap", "formats: [.png]"),
              HasSubstr("is not one of .bt, .ot, .json"));
  EXPECT_THAT(configError("export.multimap", "prefix: ../x"), HasSubstr("plain file name"));
}

}  // namespace
}  // namespace cellmap
