// Tile folders: tiles written by one or several writers, merged into exactly stock's .bt and .ot
// bytes one tile at a time, read back into stock's tree, and counted as `cellmap stats` counts
// the merged map — on random clouds at every tile depth (0 and 16 included), lazy and eager,
// pruned and not, with empty folders and tiles pruned away above the tile depth.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "pipeline/registry.hpp"
#include "stages/mapping/mapping_stages.hpp"
#include "stages/mapping/octomap_insert.hpp"
#include "stages/mapping/octree_compare.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/mapping/octree_stats.hpp"
#include "stages/mapping/tile_folder.hpp"
#include "stages/mapping/tiled_insert.hpp"
#include "tests/support/stage_harness.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/tile_folders.hpp"

namespace cellmap {
namespace {

std::string bytesOf(const octomap::OcTree& tree, bool binary) {
  std::ostringstream out;
  if (binary)
    (void)tree.writeBinaryConst(out);
  else
    (void)tree.write(out);
  return out.str();
}

/// The first way the folder's merge, read-back or stats differ from stock's tree ("" if none).
std::string folderDifference(const octomap::OcTree& stock, const std::filesystem::path& dir) {
  const tiles::TileFolder folder = tiles::TileFolder::open(dir);
  if (folder.mergedNodes() != stock.size())
    return "node count " + std::to_string(folder.mergedNodes()) + " vs stock's " +
           std::to_string(stock.size());
  for (const bool binary : {true, false}) {
    const auto out = dir.parent_path() / (binary ? "merged.bt" : "merged.ot");
    tiles::mergeTileFolder(folder, out);
    if (test::readFile(out) != bytesOf(stock, binary))
      return std::string("the merged ") + (binary ? ".bt" : ".ot") + " differs from stock's";
  }
  // The tiles themselves, spliced: stock's tree node for node.
  tiles::TileSet set;
  for (std::size_t i = 0; i < folder.tiles().size(); ++i) {
    tiles::TileFolder::Loaded tile = folder.load(i);
    set.tiles.push_back(tile.set.tiles.front());
    tile.set.tiles.front().root = nullptr;
  }
  const auto spliced = folder.emptyTree();
  tiles::spliceTiles(std::move(set), folder.tree().depth, folder.tree().pruned, *spliced);
  if (const std::string d = octreeDifference(stock, *spliced); !d.empty()) return "spliced: " + d;
  const auto read = readOctree(dir.parent_path() / "merged.ot");
  if (toJson(tiles::tileFolderStats(folder)) != toJson(octreeStats(*read)))
    return "stats differ: " + toJson(tiles::tileFolderStats(folder)).dump() + " vs " +
           toJson(octreeStats(*read)).dump();
  return "";
}

/// Lazy and pruned (the default) at each of `depths`, the other three combinations of lazy_eval
/// and prune at the first two.
void expectStocksBytes(const SensorCloud& cloud, double resolution, std::vector<int> depths) {
  const test::TempDir dir;
  OctomapOptions options;
  options.resolution_m = resolution;
  options.threads = 2;
  for (const bool lazy : {true, false})
    for (const bool prune : {true, false}) {
      options.lazy_eval = lazy;
      options.prune = prune;
      options.method = InsertMethod::Stock;
      const auto stock = buildOctree(cloud, options).tree;
      for (std::size_t i = 0; i < depths.size() && (i < 2 || (lazy && prune)); ++i) {
        const int depth = depths[i];
        options.method = InsertMethod::Tiled;
        options.tile_depth = depth;
        const auto folder =
            dir / ("t" + std::to_string(depth) + (lazy ? "l" : "e") + (prune ? "p" : "n")) /
            "tiles";
        (void)test::writeTiles(cloud, options, folder);
        EXPECT_EQ(folderDifference(*stock, folder), "")
            << "tile depth " << depth << ", lazy " << lazy << ", prune " << prune;
      }
    }
}

TEST(TileFolder, MergesIntoStocksBytesAtEveryTileDepth) {
  expectStocksBytes(test::wallCloud(test::kSeed, 8), 0.01, {0, 9, 1, 3, 5, 11, -1});
}

TEST(TileFolder, MergesIntoStocksBytesWithTilesOfOneVoxel) {
  // Depth 16: a file per voxel, so a coarse map.
  expectStocksBytes(test::wallCloud(test::kSeed + 3, 2), 0.08, {16, 13});
}

TEST(TileFolder, SeveralWritersFillOneFolder) {
  const test::TempDir dir;
  const SensorCloud cloud = test::wallCloud(test::kSeed + 1, 8);
  OctomapOptions options;
  options.resolution_m = 0.02;
  options.method = InsertMethod::Stock;
  const auto stock = buildOctree(cloud, options).tree;
  options.method = InsertMethod::Tiled;
  for (const int depth : {4, 7}) {
    options.tile_depth = depth;
    const auto folder = dir / ("d" + std::to_string(depth)) / "tiles";
    (void)test::writeTiles(cloud, options, folder, 3);
    EXPECT_EQ(folderDifference(*stock, folder), "") << "tile depth " << depth;
  }
}

TEST(TileFolder, AnEmptyCloudIsAnEmptyFolderAndAnEmptyMap) {
  const test::TempDir dir;
  SensorCloud cloud;
  cloud.passes = {"p"};
  OctomapOptions options;
  options.method = InsertMethod::Stock;
  const auto stock = buildOctree(cloud, options).tree;
  options.method = InsertMethod::Tiled;
  (void)test::writeTiles(cloud, options, dir / "out" / "tiles");
  EXPECT_EQ(folderDifference(*stock, dir / "out" / "tiles"), "");
}

TEST(TileFolder, EveryTileFileIsAnOctoMapFile) {
  const test::TempDir dir;
  OctomapOptions options;
  options.resolution_m = 0.01;
  options.method = InsertMethod::Tiled;
  options.tile_depth = 6;
  (void)test::writeTiles(test::wallCloud(test::kSeed + 2, 4), options, dir / "tiles");
  const tiles::TileFolder folder = tiles::TileFolder::open(dir / "tiles");
  ASSERT_FALSE(folder.tiles().empty());
  for (const tiles::TileEntry& tile : folder.tiles()) {
    const auto tree = readOctree(dir / "tiles" / tile.file);
    EXPECT_EQ(tree->size(), tile.nodes + 6) << tile.file;
  }
}

TEST(TileFolder, MapOctomapOutputTilesWritesTheFolderAndNoMap) {
  Registry registry;
  registerMappingStages(registry);
  // Tiled is the default method; another with output: tiles is refused at the key.
  EXPECT_EQ(test::configErrorOf(registry, "map.octomap", "output: tiles"), "no error");
  EXPECT_NE(test::configErrorOf(registry, "map.octomap", "method: parallel\noutput: tiles")
                .find("(map.octomap).output: tiles needs method: tiled"),
            std::string::npos);
  const test::TempDir dir;
  const SensorCloud cloud = test::wallCloud(test::kSeed + 4, 3);
  Artifacts artifacts;
  artifacts.put("cloud", cloud);
  const auto run =
      test::runStage(registry, "map.octomap", "resolution: 10 mm\nmethod: tiled\noutput: tiles",
                     artifacts, dir / "out");
  EXPECT_FALSE(artifacts.has("octree"));
  OctomapOptions options;
  options.resolution_m = 0.01;
  options.method = InsertMethod::Stock;
  const auto stock = buildOctree(cloud, options).tree;
  EXPECT_EQ(folderDifference(*stock, dir / "out" / "tiles"), "");
  EXPECT_GT(run.stats["tiles"].get<int>(), 0);
}

}  // namespace
}  // namespace cellmap
