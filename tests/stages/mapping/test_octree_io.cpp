// The one OctoMap reader (stages/mapping/octree_io.hpp) on crafted files: headers that a line
// parse and OctoMap's token parse would read differently, resolutions and counts out of range,
// records that are corrupt, too deep or followed by other bytes; and on real maps.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>

#include <cmath>
#include <cstring>
#include <random>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "stages/mapping/octree_io.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

/// A random tree of occupied and free leaves, inner occupancy up to date.
octomap::OcTree randomTree(unsigned seed, double resolution = 0.05) {
  octomap::OcTree tree(resolution);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> xyz(-2.0f, 2.0f);
  for (int i = 0; i < 400; ++i)
    tree.updateNode(octomap::point3d(xyz(rng), xyz(rng), xyz(rng)), i % 3 != 0, true);
  tree.updateInnerOccupancy();
  return tree;
}

std::string btBytes(const octomap::OcTree& tree) {
  std::ostringstream s;
  tree.writeBinaryConst(s);
  return s.str();
}

std::string otBytes(const octomap::OcTree& tree) {
  std::ostringstream s;
  tree.write(s);
  return s.str();
}

/// The file's header lines replaced by `header` (everything up to and with the `data` line).
std::string withHeader(const std::string& file, const std::string& header) {
  return header + file.substr(file.find("\ndata\n") + 6);
}

/// readOctree's refusal of `bytes` as `name`, or "accepted".
std::string refusal(const test::TempDir& dir, const std::string& name, const std::string& bytes) {
  const fs::path file = test::writeFile(dir / name, bytes);
  try {
    (void)readOctree(file);
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, file.string());
    return e.what();
  }
  return "accepted";
}

TEST(OctreeReader, ReadsWhatOctomapWritesNodeForNode) {
  test::TempDir dir;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const octomap::OcTree tree = randomTree(seed);
    const auto bt = readOctree(test::writeFile(dir / "m.bt", btBytes(tree)));
    const auto ot = readOctree(test::writeFile(dir / "m.ot", otBytes(tree)));
    for (const auto* read : {bt.get(), ot.get()}) {
      EXPECT_EQ(read->size(), tree.size());
      EXPECT_DOUBLE_EQ(read->getResolution(), tree.getResolution());
    }
    // .ot keeps every node's log-odds; .bt every leaf's occupancy.
    auto a = tree.begin_tree(), b = ot->begin_tree();
    for (; a != tree.end_tree() && b != ot->end_tree(); ++a, ++b) {
      ASSERT_EQ(a.getKey(), b.getKey());
      ASSERT_EQ(a.getDepth(), b.getDepth());
      ASSERT_FLOAT_EQ(a->getLogOdds(), b->getLogOdds());
    }
    EXPECT_TRUE(a == tree.end_tree() && b == ot->end_tree());
    for (auto l = tree.begin_leafs(); l != tree.end_leafs(); ++l) {
      const auto* node = bt->search(l.getKey(), static_cast<unsigned>(l.getDepth()));
      ASSERT_NE(node, nullptr);
      EXPECT_EQ(bt->isNodeOccupied(node), tree.isNodeOccupied(*l));
    }
    const BinaryOctree binary = readBinaryOctree(dir / "m.bt");
    EXPECT_EQ(binary.nodes, tree.size());
    EXPECT_DOUBLE_EQ(binary.resolution_m, tree.getResolution());
  }
}

TEST(OctreeReader, RecomputesTheInnerValuesOfAnOt) {
  // An .ot whose root claims a lower log-odds than its occupied leaf: the Multimap takes inner
  // values as the maximum of the subtree, so they are recomputed on reading.
  octomap::OcTree tree(0.1);
  tree.updateNode(octomap::point3d(0.05f, 0.05f, 0.05f), true);
  tree.updateInnerOccupancy();
  tree.getRoot()->setLogOdds(-2.0f);
  test::TempDir dir;
  const auto read = readOctree(test::writeFile(dir / "m.ot", otBytes(tree)));
  EXPECT_GT(read->getRoot()->getLogOdds(), 0.0f);
  EXPECT_TRUE(read->isNodeOccupied(read->getRoot()));
}

TEST(OctreeReader, RefusesHeadersThatOctomapWouldReadDifferently) {
  test::TempDir dir;
  const std::string bt = btBytes(randomTree(7));
  const std::string magic = "# Octomap OcTree binary file\n";
  const std::string size = std::to_string(randomTree(7).size());
  const auto header = [&](const std::string& lines) { return withHeader(bt, magic + lines); };
  const std::string good = "id OcTree\nsize " + size + "\nres 0.05\ndata\n";
  EXPECT_EQ(refusal(dir, "ok.bt", header(good)), "accepted");
  // Comments, blank lines, CRLF, tabs and a comment after the magic line are read alike.
  EXPECT_EQ(refusal(dir, "ok.bt",
                    header("# a comment\n\n id\tOcTree \r\n  # another\nsize " + size +
                           "\r\nres 5e-2\ndata\r\n")),
            "accepted");

  const std::vector<std::pair<std::string, std::vector<std::string>>> refused{
      {"id OcTree\nsize " + size + "\nres 0.05 data\ndata\n", {":4", "after the value"}},
      {"id\nOcTree\nsize " + size + "\nres 0.05\ndata\n", {":2", "got no value"}},
      {"id OcTree size " + size + "\nres 0.05\ndata\n", {":2", "'size' after the value"}},
      {"id OcTree\nsize " + size + "\nres\n0.05\ndata\n", {":4", "no value"}},
      {"id OcTree\nsize " + size + "\nres 0.05\ndata x\n", {":5", "'data' alone"}},
      {"id OcTree\nsize " + size + "\nres 0.05\nres 0.05\ndata\n", {":5", "twice"}},
      {"id OcTree\nsize " + size + "\nres 0.05\nfoo 1\ndata\n", {":5", "unknown header entry"}},
      {"id OcTree\nres 0.05\ndata\n", {"no 'size'"}},
      {"size " + size + "\nres 0.05\ndata\n", {"no 'id'"}},
      {"id Oc-Tree\nsize " + size + "\nres 0.05\ndata\n", {":2", "tree type"}},
      {"id OcTree\nsize +" + size + "\nres 0.05\ndata\n", {":3", "node count"}},
      {"id OcTree\nsize " + size + ".0\nres 0.05\ndata\n", {":3", "node count"}},
      {"id OcTree\nsize " + size + "\nres 0x1p-3\ndata\n", {":4", "decimal number"}},
      {"id OcTree\nsize " + size + "\nres 0.05.1\ndata\n", {":4", "decimal number"}},
      {"id OcTree\nsize " + size + "\nres 5e\ndata\n", {":4", "decimal number"}},
      {"id OcTree\nsize " + size + "\nres .\ndata\n", {":4", "decimal number"}},
      {"id OcTree\nsize " + size + "\nres nan\ndata\n", {":4", "decimal number"}},
      {"id OcTree\nsize " + size + "\nres -inf\ndata\n", {":4", "decimal number"}},
      {"id OcTree\nsize " + size + "\nres 1e999\ndata\n", {":4", "res"}},
      {"id OcTree\nsize " + size + "\nres 1e-300\ndata\n", {":4", "1e-06 m to 100 m"}},
      {"id OcTree\nsize " + size + "\nres 0\ndata\n", {":4", "1e-06 m to 100 m"}},
      {"id OcTree\nsize " + size + "\nres 100.5\ndata\n", {":4", "1e-06 m to 100 m"}},
  };
  EXPECT_THAT(refusal(dir, "bad.bt", magic + "id OcTree\nsize " + size + "\nres 0.05\n"),
              HasSubstr("no 'data' line"));
  for (const auto& [lines, parts] : refused) {
    const std::string why = refusal(dir, "bad.bt", header(lines));
    for (const auto& part : parts) EXPECT_THAT(why, HasSubstr(part)) << lines;
  }
}

TEST(OctreeReader, TheResolutionRangeIsInclusive) {
  test::TempDir dir;
  octomap::OcTree fine(kMinResolution_m), coarse(kMaxResolution_m);
  fine.updateNode(octomap::point3d(0.0f, 0.0f, 0.0f), true);
  coarse.updateNode(octomap::point3d(0.0f, 0.0f, 0.0f), true);
  EXPECT_DOUBLE_EQ(readOctree(test::writeFile(dir / "f.bt", btBytes(fine)))->getResolution(),
                   kMinResolution_m);
  EXPECT_DOUBLE_EQ(readOctree(test::writeFile(dir / "c.ot", otBytes(coarse)))->getResolution(),
                   kMaxResolution_m);
}

TEST(OctreeReader, RefusesRecordsThatDoNotFitTheHeader) {
  test::TempDir dir;
  const octomap::OcTree tree = randomTree(9);
  const std::string bt = btBytes(tree), ot = otBytes(tree);
  EXPECT_THAT(refusal(dir, "t.bt", bt + "x"), HasSubstr("1 bytes follow the last of its"));
  EXPECT_THAT(refusal(dir, "t.ot", ot + std::string(5, '\0')), HasSubstr("5 bytes follow"));
  // A node count in the header that the records do not have, either way.
  const std::string n = std::to_string(tree.size());
  const auto resized = [&](const std::string& file, std::size_t nodes) {
    std::string out = file;
    out.replace(out.find("size " + n), 5 + n.size(), "size " + std::to_string(nodes));
    return out;
  };
  EXPECT_THAT(refusal(dir, "t.bt", resized(bt, tree.size() + 1)), HasSubstr("truncated"));
  EXPECT_THAT(refusal(dir, "t.bt", resized(bt, tree.size() - 1)), HasSubstr("more nodes than"));
  EXPECT_THAT(refusal(dir, "t.ot", resized(ot, 0)), HasSubstr("the header says 0 nodes"));
  // A NaN log-odds in the first record of an .ot.
  std::string nan_ot = ot;
  const float nan = std::nanf("");
  std::memcpy(&nan_ot[ot.find("\ndata\n") + 6], &nan, sizeof nan);
  EXPECT_THAT(refusal(dir, "t.ot", nan_ot), HasSubstr("node 1 (depth first)"));
}

TEST(OctreeReader, BinaryFilesOfOtherOccupancyTreesAreOcTrees) {
  // A ColorOcTree's .bt holds the same occupancy bits; its .ot holds colours and is refused.
  octomap::ColorOcTree color(0.1);
  color.updateNode(octomap::point3d(0.1f, 0.2f, 0.3f), true);
  std::ostringstream bt;
  color.writeBinaryConst(bt);
  test::TempDir dir;
  EXPECT_EQ(readOctree(test::writeFile(dir / "c.bt", bt.str()))->size(), color.size());
  EXPECT_THAT(refusal(dir, "c.bt",
                      withHeader(bt.str(),
                                 "# Octomap OcTree binary file\nid "
                                 "CountingOcTree\nsize " +
                                     std::to_string(color.size()) + "\nres 0.1\ndata\n")),
              HasSubstr("CountingOcTree, not an OcTree"));
}

TEST(OctreeReader, RealMapsReadTheSameBothWays) {
  CELLMAP_REQUIRE_SHARED_DATA(maps, "octomaps");
  for (const char* name : {"geb079.bt", "fr_078_tidyup.bt"}) {
    const auto tree = readOctree(maps / name);
    const BinaryOctree binary = readBinaryOctree(maps / name);
    EXPECT_EQ(binary.nodes, tree->size()) << name;
    EXPECT_EQ(binary.data_offset + binary.data().size(), fs::file_size(maps / name));
    // OctoMap's own reader agrees.
    octomap::OcTree stock(0.1);
    ASSERT_TRUE(stock.readBinary((maps / name).string()));
    EXPECT_EQ(stock.size(), tree->size());
    EXPECT_EQ(stock.getNumLeafNodes(), tree->getNumLeafNodes());
  }
}

}  // namespace
}  // namespace cellmap
