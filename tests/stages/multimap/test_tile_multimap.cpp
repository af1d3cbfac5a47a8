// The Multimap of a tile folder, one tile at a time, against the Multimap of the merged map: the
// same tree node for node and the same statistics, for paths whose areas cross tile borders, at
// several tile depths, with both area tests and both unknown-space policies, and for a path
// outside the map.
#include <gtest/gtest.h>

#include "pipeline/core/error.hpp"
#include "stages/mapping/octree_compare.hpp"
#include "stages/multimap/stage/tile_multimap.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/tile_folders.hpp"

namespace cellmap::multimap {
namespace {

ProcessPath pathThrough(std::initializer_list<Eigen::Vector3d> points) {
  ProcessPath path;
  for (const Eigen::Vector3d& p : points) {
    Waypoint w;
    w.position = p;
    path.waypoints.push_back(w);
  }
  return path;
}

/// The first difference between the two Multimaps ("" if none).
std::string multimapDifference(const Multimap& a, const Multimap& b) {
  if (const std::string d = octreeDifference(*a.tree, *b.tree); !d.empty()) return d;
  for (std::size_t d = 0; d < a.stats.per_depth.size(); ++d) {
    const MultimapDepthRow &x = a.stats.per_depth[d], &y = b.stats.per_depth[d];
    if (x.source_nodes != y.source_nodes || x.source_leaves != y.source_leaves ||
        x.multimap_nodes != y.multimap_nodes || x.multimap_leaves != y.multimap_leaves)
      return "the statistics differ at depth " + std::to_string(d);
  }
  if (a.stats.source_memory_bytes != b.stats.source_memory_bytes ||
      a.stats.cut_leaves != b.stats.cut_leaves ||
      a.stats.unknown_occupied_leaves != b.stats.unknown_occupied_leaves)
    return "the statistics' totals differ";
  if (a.warnings != b.warnings) return "the warnings differ";
  return "";
}

TEST(TileMultimap, SameMultimapAsTheMergedMap) {
  const test::TempDir dir;
  const SensorCloud cloud = test::wallCloud(test::kSeed, 8);
  OctomapOptions options;
  options.resolution_m = 0.01;
  options.method = InsertMethod::Stock;
  const auto merged = buildOctree(cloud, options).tree;
  // Through the middle, where the tiles of every depth meet (key 32768 is coordinate 0).
  const ProcessPath path = pathThrough({{-0.2, -0.15, 0.0}, {0.0, 0.0, 0.02}, {0.2, 0.1, -0.05}});
  options.method = InsertMethod::Tiled;
  for (const int depth : {0, 1, 4, 7, 10}) {
    options.tile_depth = depth;
    const auto folder_dir = dir / ("d" + std::to_string(depth));
    (void)test::writeTiles(cloud, options, folder_dir);
    const tiles::TileFolder folder = tiles::TileFolder::open(folder_dir);
    for (const AreaTest test : {AreaTest::Intersects, AreaTest::Center})
      for (const UnknownPolicy unknown : {UnknownPolicy::Keep, UnknownPolicy::Occupied}) {
        MultimapConfig config;
        config.radii_m = {0.03, 0.08};
        config.min_voxel_m = 0.02;
        config.max_voxel_m = 0.16;
        config.area_test = test;
        config.unknown = unknown;
        Multimap whole = build(*merged, path, config);
        addSourceStats(whole.stats, *merged, *whole.tree);
        const Multimap tiled = buildFromTiles(folder, path, config);
        EXPECT_EQ(multimapDifference(whole, tiled), "")
            << "tile depth " << depth << ", area test " << static_cast<int>(test) << ", unknown "
            << static_cast<int>(unknown);
      }
  }
}

TEST(TileMultimap, APathOutsideTheMapIsRefusedOrBuiltAtTheOutsideDepth) {
  const test::TempDir dir;
  OctomapOptions options;
  options.resolution_m = 0.01;
  options.method = InsertMethod::Stock;
  const SensorCloud cloud = test::wallCloud(test::kSeed + 1, 3);
  const auto merged = buildOctree(cloud, options).tree;
  options.method = InsertMethod::Tiled;
  options.tile_depth = 6;
  (void)test::writeTiles(cloud, options, dir / "tiles");
  const tiles::TileFolder folder = tiles::TileFolder::open(dir / "tiles");
  const ProcessPath far = pathThrough({{5.0, 5.0, 5.0}, {5.5, 5.0, 5.0}});
  MultimapConfig config;
  EXPECT_THROW((void)buildFromTiles(folder, far, config), ConfigError);
  config.allow_path_outside_map = true;
  Multimap whole = build(*merged, far, config);
  addSourceStats(whole.stats, *merged, *whole.tree);
  EXPECT_EQ(octreeDifference(*whole.tree, *buildFromTiles(folder, far, config).tree), "");
}

}  // namespace
}  // namespace cellmap::multimap
