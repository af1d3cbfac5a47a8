// The guarantees on the real maps beside the checkout (../shared/data/octomaps), with paths
// through their occupied space and the paper's Multimap 1 scaled to each map's resolution (the
// paper's 3.2 mm map: radii and voxel sizes × res / 3.2 mm give the same depth plan 13/12/11,
// d_out 10). The counts config/paper_experiment.md states for them are read from it and compared.
#include <gtest/gtest.h>

#include <cstdio>

#include "stages/mapping/octree_io.hpp"
#include "stages/multimap/guarantees.hpp"
#include "stages/multimap/multimap.hpp"
#include "stages/multimap/path_through_map.hpp"
#include "stages/multimap/reference.hpp"
#include "tests/stages/multimap/multimap_test_trees.hpp"
#include "tests/support/doc_numbers.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::multimap {
namespace {

MultimapConfig paperMultimap1Scaled(double res) {
  const double k = res / 0.0032;
  MultimapConfig c;
  c.radii_m = {0.07 * k, 0.14 * k, 0.25 * k};
  c.min_voxel_m = 0.04 * k;
  c.max_voxel_m = 0.30 * k;
  return c;
}

class RealMap : public ::testing::TestWithParam<const char*> {};

TEST_P(RealMap, GuaranteesHoldAndTheBuilderMatchesTheReference) {
  CELLMAP_REQUIRE_SHARED_DATA(dir, "octomaps");
  const auto source = readOctree(dir / GetParam());
  const ProcessPath path = pathThroughOccupiedSpace(*source, 4);
  ASSERT_EQ(path.waypoints.size(), 4u);
  MultimapConfig config = paperMultimap1Scaled(source->getResolution());

  // intersects, keep: every guarantee, and node for node the reference.
  Multimap mm = build(*source, path, config);
  EXPECT_TRUE(mm.warnings.empty());
  EXPECT_EQ(mm.plan.area_depths, (std::vector<int>{13, 12, 11}));
  EXPECT_EQ(mm.stats.stale_subtrees, 0u);
  const GuaranteeReport g =
      checkGuarantees(*source, *mm.tree, mm.areas, mm.plan.d_out, AreaTest::Intersects);
  EXPECT_TRUE(g.ok(AreaTest::Intersects)) << g.summary();
  EXPECT_GT(g.tube_leaves, 0u);
  const auto ref =
      buildReference(*source, mm.areas, mm.plan.d_out, AreaTest::Intersects, UnknownPolicy::Keep);
  EXPECT_EQ(multimap::test::firstDifference(*mm.tree, *ref), "");
  addSourceStats(mm.stats, *source, *mm.tree);
  EXPECT_LT(mm.stats.multimap_nodes, mm.stats.source_nodes);
  std::printf("%s, intersects:\n%s", GetParam(), formatMultimapTable(mm.stats).c_str());

  // center, occupied: conservative and structural; the tube leaves left coarser are counted.
  config.area_test = AreaTest::Center;
  config.unknown = UnknownPolicy::Occupied;
  const Multimap center = build(*source, path, config);
  const GuaranteeReport gc =
      checkGuarantees(*source, *center.tree, center.areas, center.plan.d_out, AreaTest::Center);
  EXPECT_TRUE(gc.ok(AreaTest::Center)) << gc.summary();
  std::printf(
      "%s, center: %zu of %zu tube leaves coarser than depth %d; %zu cut leaves over "
      "unknown space made occupied\n",
      GetParam(), gc.tube_coarser, gc.tube_leaves, center.plan.area_depths[0],
      center.stats.unknown_occupied_leaves);
  RecordProperty("center_tube_coarser", static_cast<int>(gc.tube_coarser));
  EXPECT_GT(gc.tube_coarser, 0u);  // DESIGN.md: the point test does not guarantee the tube
  // config/paper_experiment.md: "155 of 888 tube leaves on `geb079.bt` and 62 of 584 on ...;
  // 0 with `intersects`".
  const cellmap::test::Doc doc("config/paper_experiment.md");
  const std::string counted =
      "([0-9]+) of ([0-9]+) (?:tube leaves )?on `" + std::string(GetParam()) + "`";
  doc.expect(counted, static_cast<double>(gc.tube_coarser), 1);
  doc.expect(counted, static_cast<double>(gc.tube_leaves), 2);
  doc.expect("depth plan; ([0-9]+) with `intersects`", static_cast<double>(g.tube_coarser));

  // The Multimap is an ordinary OcTree: the .ot reads back identical.
  std::stringstream ot;
  ASSERT_TRUE(center.tree->write(ot));
  std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read(ot));
  const auto* read_tree = dynamic_cast<const octomap::OcTree*>(read.get());
  ASSERT_TRUE(read_tree);
  EXPECT_EQ(multimap::test::firstDifference(*center.tree, *read_tree), "");

  // Built straight from the file's records: the same Multimaps, without the tree in memory.
  const BinaryOctree binary = readBinaryOctree(dir / GetParam());
  EXPECT_EQ(
      multimap::test::firstDifference(
          *center.tree, *buildFromBinary(binary.data(), binary.resolution_m, path, config).tree),
      "");
  config.area_test = AreaTest::Intersects;
  config.unknown = UnknownPolicy::Keep;
  EXPECT_EQ(multimap::test::firstDifference(
                *mm.tree, *buildFromBinary(binary.data(), binary.resolution_m, path, config).tree),
            "");
}

INSTANTIATE_TEST_SUITE_P(Octomaps, RealMap, ::testing::Values("geb079.bt", "fr_078_tidyup.bt"),
                         [](const auto& info) { return std::string(info.param).substr(0, 6); });

}  // namespace
}  // namespace cellmap::multimap
