// The tile tree helpers: a subtree's records are the bytes OctoMap's .ot writer writes for it,
// read back they give the same tree, broken records are refused by name; tiles cut out of a tree
// and spliced back give that tree.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "pipeline/core/error.hpp"
#include "stages/mapping/octree_compare.hpp"
#include "stages/mapping/octree_splice.hpp"
#include "stages/mapping/tile_tree.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

/// A tree with scattered voxels, some updated as free, some occupied, pruned.
octomap::OcTree randomTree(unsigned seed) {
  octomap::OcTree tree(0.05);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (int i = 0; i < 3000; ++i)
    tree.updateNode(octomap::point3d(u(rng), u(rng), u(rng)), i % 3 == 0);
  // A solid block, so that pruning collapses nodes.
  for (float x = 0.0f; x < 0.8f; x += 0.05f)
    for (float y = 0.0f; y < 0.8f; y += 0.05f)
      for (float z = 0.0f; z < 0.8f; z += 0.05f) tree.updateNode(octomap::point3d(x, y, z), true);
  tree.updateInnerOccupancy();
  tree.prune();
  return tree;
}

/// The body of OctoMap's .ot file for the tree (what follows the header's "data" line).
std::string otBody(const octomap::OcTree& tree) {
  std::ostringstream s;
  tree.write(s);
  const std::string all = s.str();
  const std::size_t data = all.find("data\n");
  return all.substr(data + 5);
}

/// Detached copies of the tree's nodes at `depth`, as tiles.
tiles::TileSet cutTiles(const octomap::OcTree& tree, unsigned depth) {
  tiles::TileSet set;
  const auto walk = [&](const auto& self, const octomap::OcTreeNode* node, unsigned d,
                        std::uint64_t code) -> void {
    if (d == depth) {
      std::string records;
      tiles::appendRecords(tree, node, records);
      std::size_t pos = 0, nodes = 0;
      octomap::OcTreeNode* copy = tiles::parseRecords(records, pos, d, nodes, "test");
      EXPECT_EQ(pos, records.size());
      set.tiles.push_back({code, copy, nodes});
      return;
    }
    for (unsigned i = 0; i < 8; ++i)
      if (tree.nodeChildExists(node, i))
        self(self, tree.getNodeChild(node, i), d + 1, code << 3 | i);
  };
  walk(walk, tree.getRoot(), 0, 0);
  return set;
}

TEST(TileTree, RecordsAreOctomapsFullFormatBytes) {
  const octomap::OcTree tree = randomTree(test::kSeed);
  std::string records;
  tiles::appendRecords(tree, tree.getRoot(), records);
  EXPECT_EQ(records, otBody(tree));
  std::string none;
  tiles::appendRecords(tree, nullptr, none);
  EXPECT_TRUE(none.empty());
}

TEST(TileTree, TilesCutAndSplicedBackAreTheTree) {
  const octomap::OcTree tree = randomTree(test::kSeed + 1);
  for (const unsigned depth : {0u, 1u, 3u, 7u, 12u}) {
    tiles::TileSet set = cutTiles(tree, depth);
    // Shuffled: the order of the tiles does not matter.
    std::shuffle(set.tiles.begin(), set.tiles.end(), std::mt19937(depth));
    octomap::OcTree spliced(tree.getResolution());
    tiles::spliceTiles(std::move(set), depth, true, spliced);
    EXPECT_TRUE(set.tiles.empty());
    EXPECT_EQ(octreeDifference(tree, spliced), "") << "depth " << depth;
    EXPECT_EQ(otBody(spliced), otBody(tree)) << "depth " << depth;
  }
}

TEST(TileTree, SplicingPrunesAboveTheTilesLikeOctomap) {
  // Eight tiles at depth 15, each a full block of occupied voxels, updated lazily: finished, each
  // is a leaf of one value, and their parent (above the tile depth) must collapse as prune() does.
  octomap::OcTree tree(0.1);
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 4; ++y)
      for (int z = 0; z < 4; ++z)
        for (int k = 0; k < 3; ++k)
          tree.updateNode(octomap::OcTreeKey(32768 + x, 32768 + y, 32768 + z), true, true);
  tree.updateInnerOccupancy();
  octomap::OcTree pruned(tree);
  pruned.prune();
  ASSERT_LT(pruned.size(), tree.size());
  tiles::TileSet set = cutTiles(tree, 15);
  for (tiles::TileTree& t : set.tiles) tiles::finishSubtree(tree, t.root, 15, 17, true, t.nodes);
  octomap::OcTree spliced(0.1);
  tiles::spliceTiles(std::move(set), 15, true, spliced);
  EXPECT_EQ(octreeDifference(pruned, spliced), "");
  EXPECT_EQ(spliced.size(), pruned.size());
}

TEST(TileTree, BrokenRecordsAreRefusedByName) {
  const octomap::OcTree tree = randomTree(test::kSeed + 2);
  std::string records;
  tiles::appendRecords(tree, tree.getRoot(), records);
  const auto refused = [](const std::string& data, unsigned depth, const std::string& expected) {
    std::size_t pos = 0, nodes = 0;
    try {
      octomap::OcTreeNode* root = tiles::parseRecords(data, pos, depth, nodes, "tile 7");
      splice::deleteSubtree(root);
      ADD_FAILURE() << "accepted; expected: " << expected;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("tile 7"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  refused(records.substr(0, records.size() - 3), 0, "end inside a record");
  refused("", 0, "end inside a record");
  std::string nan = records;
  const float bad = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&nan[5], &bad, sizeof bad);
  refused(nan, 0, "non-finite");
  // The same records read as a tile at depth 12 go below the leaf depth.
  refused(records, 12, "below the leaf depth 16");
}

}  // namespace
}  // namespace cellmap
