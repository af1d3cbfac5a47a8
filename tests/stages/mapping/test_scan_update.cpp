// The pieces of the parallel insertion: the cell encoding, the key set, one scan's updates against
// OctoMap's computeUpdate, and the updater against updateNode.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <unordered_map>

#include "stages/mapping/octree_compare.hpp"
#include "stages/mapping/scan_update.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

octomap::OcTreeKey randomKey(std::mt19937& rng) {
  std::uniform_int_distribution<int> k(0, 0xffff);
  return octomap::OcTreeKey(static_cast<octomap::key_type>(k(rng)),
                            static_cast<octomap::key_type>(k(rng)),
                            static_cast<octomap::key_type>(k(rng)));
}

TEST(PackedCell, RoundTripsAndSortsDepthFirst) {
  std::mt19937 rng(test::kSeed);
  for (int i = 0; i < 10000; ++i) {
    const octomap::OcTreeKey key = randomKey(rng);
    const PackedCell cell = packKey(key);
    EXPECT_EQ(cell & kOccupiedBit, 0u);
    ASSERT_EQ(unpackKey(cell), key);
    ASSERT_EQ(unpackKey(cell | kOccupiedBit), key);
    // The three bits of each level are OctoMap's child index at that level.
    for (int depth = 0; depth < 16; ++depth)
      ASSERT_EQ((cell >> (1 + 3 * depth)) & 7u, octomap::computeChildIdx(key, depth));
  }
  // Sorted cells come in the order of OctoMap's depth-first leaf iteration.
  octomap::OcTree tree(0.1);
  std::vector<PackedCell> cells;
  for (int i = 0; i < 2000; ++i) {
    const octomap::OcTreeKey key = randomKey(rng);
    tree.updateNode(key, true);
    cells.push_back(packKey(key));
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  std::vector<PackedCell> iterated;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    iterated.push_back(packKey(it.getKey()));
  EXPECT_EQ(iterated, cells);
}

TEST(CellIndex, AgreesWithAMapThroughGrowthAndClears) {
  std::mt19937 rng(test::kSeed);
  CellIndex index;
  for (int round = 0; round < 4; ++round) {
    std::unordered_map<PackedCell, std::uint32_t> reference;
    index.clear();
    const int n = 500 << (2 * round);  // grows past the initial capacity
    for (int i = 0; i < n; ++i) {
      // Few distinct keys in a small region, so that repeats are frequent.
      const PackedCell key = packKey(octomap::OcTreeKey(
          static_cast<octomap::key_type>(32768 + rng() % 64),
          static_cast<octomap::key_type>(32768 + rng() % 64), static_cast<octomap::key_type>(7)));
      bool inserted = false;
      std::uint32_t& value = index.insert(key, static_cast<std::uint32_t>(i), inserted);
      const auto [it, fresh] = reference.emplace(key, static_cast<std::uint32_t>(i));
      ASSERT_EQ(inserted, fresh);
      ASSERT_EQ(value, it->second);
      value += 1;
      it->second += 1;
    }
    EXPECT_EQ(index.size(), reference.size());
  }
}

/// OctoMap's own update sets of one scan, as cells.
std::vector<PackedCell> stockUpdate(octomap::OcTree& tree, const octomap::Pointcloud& scan,
                                    const octomap::point3d& origin, double max_range,
                                    bool discretize) {
  // computeUpdate is protected: a subclass reaches it, exactly as insertPointCloud calls it.
  struct Open : octomap::OcTree {
    using octomap::OcTree::computeDiscreteUpdate;
    using octomap::OcTree::computeUpdate;
    using octomap::OcTree::OcTree;
  };
  Open open(tree.getResolution());
  octomap::KeySet free_cells, occupied_cells;
  if (discretize)
    open.computeDiscreteUpdate(scan, origin, free_cells, occupied_cells, max_range);
  else
    open.computeUpdate(scan, origin, free_cells, occupied_cells, max_range);
  std::vector<PackedCell> cells;
  for (const auto& k : free_cells) cells.push_back(packKey(k));
  for (const auto& k : occupied_cells) cells.push_back(packKey(k) | kOccupiedBit);
  std::sort(cells.begin(), cells.end());
  return cells;
}

TEST(ComputeScanUpdate, EqualsOctomapsComputeUpdate) {
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  octomap::OcTree geometry(0.02);
  ScanScratch scratch;
  std::vector<PackedCell> cells;
  for (int trial = 0; trial < 40; ++trial) {
    const octomap::point3d origin(0.3f * u(rng), 0.3f * u(rng), 1.0f + 0.2f * u(rng));
    octomap::Pointcloud scan;
    scratch.points.clear();
    const int n = trial == 0 ? 0 : 1 + static_cast<int>(rng() % 300);
    for (int i = 0; i < n; ++i) {
      // A fan onto a bumpy floor, some points repeated, one at the origin itself.
      octomap::point3d p(0.8f * u(rng), 0.05f * u(rng), 0.1f * u(rng));
      if (i % 17 == 0 && !scratch.points.empty()) p = scratch.points.back();
      if (i == 5) p = origin;
      scan.push_back(p);
      scratch.points.push_back(p);
    }
    for (const double max_range : {-1.0, 0.9, 1.05}) {
      for (const bool discretize : {false, true}) {
        computeScanUpdate(geometry, scratch.points, origin, max_range, discretize, scratch, cells);
        ASSERT_EQ(cells, stockUpdate(geometry, scan, origin, max_range, discretize))
            << "trial " << trial << ", max_range " << max_range << ", discretize " << discretize;
      }
    }
  }
}

// The walk steps the key as its Morton code: every axis both ways, axes that do not move (rays
// along an axis or in an axis plane), keys whose bits carry across many levels (the middle of the
// key range at the origin, 0x7fff <-> 0x8000) and rays that end at the edge of the key range.
TEST(ComputeScanUpdate, EqualsOctomapsComputeUpdateAlongAxesAndAcrossKeyCarries) {
  octomap::OcTree geometry(0.01);
  ScanScratch scratch;
  std::vector<PackedCell> cells;
  const float edge = 0.01f * 32767.0f;  // just inside the key range (327.68 m at 1 cm)
  const std::vector<octomap::point3d> origins = {
      {0.0f, 0.0f, 0.0f}, {0.005f, -0.005f, 0.015f}, {-0.31f, 0.2f, -0.0001f}, {edge, 0.0f, 0.0f}};
  for (const octomap::point3d& origin : origins) {
    octomap::Pointcloud scan;
    scratch.points.clear();
    for (int axis = 0; axis < 3; ++axis)
      for (const float sign : {-1.0f, 1.0f})
        for (const float length : {0.004f, 0.3f, 1.7f}) {
          octomap::point3d along = origin, in_plane = origin, skew = origin;
          along(axis) += sign * length;
          in_plane(axis) += sign * length;
          in_plane((axis + 1) % 3) -= 0.37f * length;
          skew(axis) += sign * length;
          skew((axis + 1) % 3) += 0.61f * length;
          skew((axis + 2) % 3) -= 0.23f * length;
          for (const octomap::point3d& p : {along, in_plane, skew}) {
            scan.push_back(p);
            scratch.points.push_back(p);
          }
        }
    for (const double max_range : {-1.0, 0.5}) {
      computeScanUpdate(geometry, scratch.points, origin, max_range, false, scratch, cells);
      ASSERT_EQ(cells, stockUpdate(geometry, scan, origin, max_range, false))
          << "origin " << origin << ", max_range " << max_range;
      EXPECT_GT(cells.size(), 100u);
    }
  }
}

TEST(TreeUpdater, EqualsUpdateNodeWithClampingInBothDirections) {
  std::mt19937 rng(test::kSeed);
  // Clamping bounds both above even odds, so that even a fresh voxel's first miss is clamped.
  for (const double clamping_min : {0.12, 0.6}) {
    octomap::OcTree stock(0.05), ours(0.05);
    for (octomap::OcTree* t : {&stock, &ours}) {
      t->setClampingThresMin(clamping_min);
      t->setClampingThresMax(0.97);
      t->setOccupancyThres(0.8);
    }
    TreeUpdater updater(ours);
    for (int scan = 0; scan < 60; ++scan) {
      std::vector<PackedCell> cells;
      for (int i = 0; i < 400; ++i) {
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(32760 + rng() % 16),
                                     static_cast<octomap::key_type>(32760 + rng() % 16),
                                     static_cast<octomap::key_type>(100 + rng() % 4));
        cells.push_back(packKey(key) | (rng() % 3 == 0 ? kOccupiedBit : 0));
      }
      std::sort(cells.begin(), cells.end());
      cells.erase(std::unique(cells.begin(), cells.end(),
                              [](PackedCell a, PackedCell b) { return a >> 1 == b >> 1; }),
                  cells.end());
      for (const PackedCell c : cells)
        stock.updateNode(unpackKey(c), (c & kOccupiedBit) != 0, true);
      updater.apply(cells);
      // Repeated hits as one call.
      const PackedCell hit = packKey(randomKey(rng));
      const auto times = static_cast<std::uint32_t>(1 + scan % 7);
      for (std::uint32_t t = 0; t < times; ++t) stock.updateNode(unpackKey(hit), true, true);
      updater.applyHits(hit, times);
    }
    for (octomap::OcTree* t : {&stock, &ours}) {
      t->updateInnerOccupancy();
      t->prune();
    }
    EXPECT_EQ(octreeDifference(stock, ours), "") << "clamping_min " << clamping_min;
    EXPECT_GT(stock.size(), 1000u);
  }
}

}  // namespace
}  // namespace cellmap
