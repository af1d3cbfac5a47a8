// buildOctree's tiled method against the stock per-profile insertPointCloud: the same tree, node by
// node and byte by byte (.bt and .ot), on random profiles made to stress the tiles (rays crossing
// many of them, far origins, points exactly on tile faces and corners, max_range cuts), for every
// option, tile depth and thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "pipeline/core/error.hpp"
#include "stages/mapping/octomap_insert.hpp"
#include "stages/mapping/octree_compare.hpp"
#include "stages/mapping/scan_update.hpp"
#include "stages/mapping/tile_owners.hpp"
#include "stages/mapping/tiled_insert.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

/// A coordinate on a tile face of depth `k` near `near` (exactly, at a power-of-two resolution).
float onFace(std::mt19937& rng, double resolution, float near) {
  const int k = std::uniform_int_distribution<int>(4, 16)(rng);
  const double edge = resolution * std::ldexp(1.0, kMaxTileDepth - k);
  return static_cast<float>(std::round(near / edge) * edge);
}

/// Random profiles: origins up to `reach` away from a 0.6 m cube of points, some far beyond it;
/// a third of the coordinates exactly on tile faces (so some points on edges and corners), a few
/// profiles empty, a few points far out (cut by max_range).
SensorCloud randomCloud(unsigned seed, double resolution, double reach) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  SensorCloud cloud;
  cloud.passes = {"p"};
  const int profiles = 40;
  for (int k = 0; k < profiles; ++k) {
    ProfileInfo info;
    info.index = static_cast<std::uint32_t>(k);
    info.T_world_sensor.translation() =
        Eigen::Vector3d(reach * unit(rng), reach * unit(rng), reach * (0.5 + 0.5 * unit(rng)));
    cloud.profiles.push_back(info);
  }
  for (int k = 0; k < profiles; ++k) {
    if (k % 13 == 7) continue;
    const int n = std::uniform_int_distribution<int>(1, 60)(rng);
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3f p(0.3f * unit(rng), 0.3f * unit(rng), 0.3f * unit(rng));
      for (int a = 0; a < 3; ++a)
        if (rng() % 3 == 0) p[a] = onFace(rng, resolution, p[a]);
      if (i % 17 == 5) p *= 3.0f;  // beyond max_range
      cloud.push(p, static_cast<std::uint32_t>(k));
    }
    // A point repeated and one in another's voxel: hits that meet misses in one profile.
    cloud.push(cloud.points.back(), static_cast<std::uint32_t>(k));
  }
  return cloud;
}

struct Case {
  double max_range = -1.0;
  bool lazy = true, discretize = false, prune = true;
  int tile_depth = -1, threads = 2;
};

std::string describe(const Case& c) {
  std::ostringstream s;
  s << "max_range " << c.max_range << ", lazy_eval " << c.lazy << ", discretize " << c.discretize
    << ", prune " << c.prune << ", tile_depth " << c.tile_depth << ", threads " << c.threads;
  return s.str();
}

/// Stock's trees by option, built once.
class StockTrees {
 public:
  StockTrees(const SensorCloud& cloud, OctomapOptions base) : cloud_(cloud), base_(base) {}
  const octomap::OcTree& operator()(const Case& c) {
    auto& tree = trees_[std::make_tuple(c.max_range, c.lazy, c.discretize, c.prune)];
    if (!tree) tree = buildOctree(cloud_, options(c, InsertMethod::Stock)).tree;
    return *tree;
  }
  OctomapOptions options(const Case& c, InsertMethod method) const {
    OctomapOptions o = base_;
    o.method = method;
    o.max_range_m = c.max_range;
    o.lazy_eval = c.lazy;
    o.discretize = c.discretize;
    o.prune = c.prune;
    o.tile_depth = c.tile_depth;
    o.threads = c.threads;
    return o;
  }

 private:
  const SensorCloud& cloud_;
  OctomapOptions base_;
  std::map<std::tuple<double, bool, bool, bool>, std::unique_ptr<octomap::OcTree>> trees_;
};

std::string tiledDifference(StockTrees& stock, const SensorCloud& cloud, const Case& c) {
  const OctomapResult tiled = buildOctree(cloud, stock.options(c, InsertMethod::Tiled));
  return octreeDifference(stock(c), *tiled.tree);
}

OctomapOptions atResolution(double resolution) {
  OctomapOptions o;
  o.resolution_m = resolution;
  return o;
}

TEST(TiledInsert, SameTreeAsStockForEveryOptionAndTileDepth) {
  // 1/64 m: tile faces are exact floats, so points lie on them, not beside them.
  const double resolution = 1.0 / 64.0;
  const SensorCloud cloud = randomCloud(test::kSeed, resolution, 1.5);
  StockTrees stock(cloud, atResolution(resolution));
  for (const double max_range : {-1.0, 1.2})
    for (const bool lazy : {true, false})
      for (const bool discretize : {false, true})
        for (const bool prune : {true, false}) {
          const Case c{max_range, lazy, discretize, prune, 11, 3};
          EXPECT_EQ(tiledDifference(stock, cloud, c), "") << describe(c);
        }
  for (int depth = -1; depth <= kMaxTileDepth; ++depth)
    for (const bool lazy : {true, false}) {
      const Case c{1.2, lazy, false, true, depth, 2};
      EXPECT_EQ(tiledDifference(stock, cloud, c), "") << describe(c);
    }
}

TEST(TiledInsert, SameTreeAsStockOnRandomCloudsDepthsAndThreads) {
  // Random clouds (also at a resolution whose faces are not exact floats), random options.
  std::mt19937 rng(test::kSeed + 1);
  for (int trial = 0; trial < 4; ++trial) {
    const double resolution = trial % 2 == 0 ? 1.0 / 64.0 : 0.02;
    const SensorCloud cloud = randomCloud(test::kSeed + 10 + trial, resolution, 2.5);
    StockTrees stock(cloud, atResolution(resolution));
    for (int threads = 1; threads <= 8; ++threads) {
      Case c;
      c.max_range = rng() % 2 ? -1.0 : 2.5;
      c.lazy = rng() % 2;
      c.discretize = rng() % 4 == 0;
      c.prune = rng() % 2;
      c.tile_depth = std::uniform_int_distribution<int>(-1, kMaxTileDepth)(rng);
      c.threads = threads;
      EXPECT_EQ(tiledDifference(stock, cloud, c), "") << "trial " << trial << ": " << describe(c);
    }
  }
}

TEST(TiledInsert, SameTreeAsStockWithClampingAboveEvenOdds) {
  // A fresh voxel's first miss is clamped up to clamping_min: a tile's root's first update too.
  OctomapOptions o = atResolution(1.0 / 64.0);
  o.clamping_min = 0.55;
  o.clamping_max = 0.9;
  o.occupancy_threshold = 0.7;
  o.prob_hit = 0.9;
  o.prob_miss = 0.45;
  const SensorCloud cloud = randomCloud(test::kSeed + 2, o.resolution_m, 1.0);
  StockTrees stock(cloud, o);
  for (const int depth : {0, 8, 16}) {
    const Case c{-1.0, true, false, true, depth, 2};
    EXPECT_EQ(tiledDifference(stock, cloud, c), "") << describe(c);
  }
}

/// Profiles that carve the same free space again and again (so that its voxels clamp, equal, and
/// get pruned between batches), and then hit points inside it and rays through it from elsewhere
/// (so that pruned nodes are updated again and must be expanded).
SensorCloud reCarvingCloud(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  SensorCloud cloud;
  cloud.passes = {"p"};
  for (int k = 0; k < 48; ++k) {
    ProfileInfo info;
    info.index = static_cast<std::uint32_t>(k);
    const bool late = k >= 32;
    info.T_world_sensor.translation() = late
                                            ? Eigen::Vector3d(0.6 * unit(rng), 0.6 * unit(rng), 0.8)
                                            : Eigen::Vector3d(0.02 * (k % 4), 0.0, 0.9);
    cloud.profiles.push_back(info);
    for (int i = 0; i < 80; ++i) {
      // A wall at z = 0 below the early origins; late profiles also hit inside the carved space.
      const float z = late && i % 3 == 0 ? 0.45f + 0.3f * unit(rng) : 0.0f;
      cloud.push(Eigen::Vector3f(0.25f * unit(rng), 0.25f * unit(rng), z),
                 static_cast<std::uint32_t>(k));
    }
  }
  return cloud;
}

TEST(TiledInsert, SameTreeAsStockWhenTilesArePrunedAsTheyGrow) {
  const double resolution = 1.0 / 64.0;
  const SensorCloud cloud = reCarvingCloud(test::kSeed + 5);
  OctomapOptions base = atResolution(resolution);
  base.tile_prune_nodes = 0;  // prune every tile whenever it has doubled
  base.batch_points = 1;      // a batch of one profile per thread
  StockTrees stock(cloud, base);
  // Pruning between batches must have happened and been undone by later updates for the test to
  // mean anything: the early profiles clamp their free space, which pruning collapses.
  const OctomapResult once =
      buildOctree(cloud, stock.options({-1.0, true, false, true, 6, 1}, InsertMethod::Tiled));
  EXPECT_GT(once.stats.growing_prunes, 10u);
  EXPECT_GT(once.stats.growing_pruned_nodes, 1000u);
  for (const bool lazy : {true, false})
    for (const bool prune : {true, false})
      for (const int depth : {0, 4, 9, 13})
        for (const int threads : {1, 3}) {
          const Case c{-1.0, lazy, false, prune, depth, threads};
          EXPECT_EQ(tiledDifference(stock, cloud, c), "") << describe(c);
        }
  // The same with random profiles (points on tile faces, far origins, max_range cuts).
  const SensorCloud random = randomCloud(test::kSeed + 6, resolution, 1.5);
  StockTrees random_stock(random, base);
  for (const int depth : {3, 11, 16}) {
    const Case c{1.2, true, false, true, depth, 2};
    EXPECT_EQ(tiledDifference(random_stock, random, c), "") << describe(c);
  }
}

TEST(TiledInsert, ReportsProgressInProfileOrderAndItsTiles) {
  const SensorCloud cloud = randomCloud(test::kSeed + 3, 0.01, 1.0);
  OctomapOptions o = atResolution(0.01);
  o.method = InsertMethod::Tiled;
  o.tile_depth = 12;
  o.threads = 3;
  std::size_t last = 0;
  const OctomapResult r = buildOctree(cloud, o, [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(done, last + 1);
    EXPECT_EQ(total, cloud.profiles.size());
    last = done;
  });
  EXPECT_EQ(last, cloud.profiles.size());
  EXPECT_EQ(r.stats.tile_depth, 12);
  EXPECT_GT(r.stats.tiles, 8u);
  EXPECT_GT(r.stats.voxel_updates, r.stats.points_inserted);
}

TEST(TiledInsert, AProgressCallbackThatThrowsStopsTheBuild) {
  const SensorCloud cloud = randomCloud(test::kSeed + 4, 0.01, 1.0);
  OctomapOptions o = atResolution(0.01);
  o.method = InsertMethod::Tiled;
  o.threads = 4;
  EXPECT_THROW((void)buildOctree(cloud, o, [](std::size_t, std::size_t) { throw Error("stop"); }),
               Error);
}

TEST(TiledInsert, AnEmptyCloudGivesAnEmptyTree) {
  SensorCloud cloud;
  cloud.passes = {"p"};
  cloud.profiles.resize(3);
  OctomapOptions o = atResolution(0.01);
  o.method = InsertMethod::Tiled;
  const OctomapResult r = buildOctree(cloud, o);
  EXPECT_EQ(r.tree->size(), 0u);
  EXPECT_EQ(r.stats.profiles_empty, 3u);
}

TEST(TiledInsert, AutoTileDepthGrowsWithTheThreadsAndShrinksWithTheExtent) {
  const SensorCloud cloud = randomCloud(test::kSeed, 0.0032, 0.3);
  const ProfileGroups groups = groupByProfile(cloud);
  const int two = autoTileDepth(cloud, groups, 0.0032, 2);
  EXPECT_GE(two, 8);
  EXPECT_LE(two, kMaxTileDepth);
  EXPECT_GT(autoTileDepth(cloud, groups, 0.0032, 64), two);
  EXPECT_LT(autoTileDepth(cloud, groups, 0.0008, 2), two);
}

/// The tree of `ranks` ranks, each growing only its TileOwners' tiles (rank_insert.hpp without
/// MPI): every rank's tiles spliced together. Adds each rank's voxel updates to `updates`, the
/// rays they did not cast to `skipped`.
std::unique_ptr<octomap::OcTree> ranksTree(const SensorCloud& cloud, const OctomapOptions& o,
                                           int ranks, std::vector<std::size_t>& updates,
                                           std::size_t& skipped) {
  const ProfileGroups groups = groupByProfile(cloud);
  auto tree = emptyTree(o);
  const unsigned depth = tileDepth(cloud, groups, o, 4 * static_cast<std::size_t>(ranks));
  const double max_range = o.max_range_m > 0.0 ? o.max_range_m : -1.0;
  tiles::TileSet all;
  for (int r = 0; r < ranks; ++r) {
    const TileOwners owners(cloud, groups, *tree, depth, max_range, ranks, r);
    OctomapInsertStats stats;
    tiles::TileSet mine = growTiles(cloud, groups, o, max_range, *tree, depth, &owners, stats, {});
    updates.push_back(stats.voxel_updates);
    skipped += stats.rays_skipped;
    for (tiles::TileTree& t : mine.tiles) {
      EXPECT_EQ(owners.owner(t.code), r);
      all.tiles.push_back(t);
      t.root = nullptr;
    }
  }
  tiles::spliceTiles(std::move(all), depth, o.prune || !o.lazy_eval, *tree);
  return tree;
}

TEST(TileOwners, RanksGrowingTheirOwnTilesGiveStocksTree) {
  // Each rank casts only the rays that may reach its tiles: a ray dropped wrongly would lose
  // voxels of a tile, so the spliced tree would differ from stock's.
  std::mt19937 rng(test::kSeed + 5);
  std::size_t total_skipped = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const double resolution = trial % 2 == 0 ? 1.0 / 64.0 : 0.02;
    const SensorCloud cloud = randomCloud(test::kSeed + 20 + trial, resolution, 2.0);
    StockTrees stock(cloud, atResolution(resolution));
    Case c;
    c.max_range = trial % 3 == 0 ? -1.0 : 1.2;
    c.lazy = rng() % 2;
    c.discretize = trial == 3;
    c.tile_depth = trial < 2 ? -1 : std::uniform_int_distribution<int>(6, kMaxTileDepth)(rng);
    const int ranks = 2 + trial % 3 * 2;
    std::vector<std::size_t> updates;
    std::size_t skipped = 0;
    const auto tree =
        ranksTree(cloud, stock.options(c, InsertMethod::Tiled), ranks, updates, skipped);
    total_skipped += skipped;
    EXPECT_EQ(octreeDifference(stock(c), *tree), "")
        << ranks << " ranks, trial " << trial << ": " << describe(c);
    // Together the ranks apply exactly the updates of one process.
    std::size_t sum = 0;
    for (const std::size_t u : updates) sum += u;
    EXPECT_EQ(sum, buildOctree(cloud, stock.options(c, InsertMethod::Tiled)).stats.voxel_updates)
        << describe(c);
  }
  EXPECT_GT(total_skipped, 0u) << "no rank skipped a ray: the filter was not tested";
}

TEST(TileOwners, BalanceTheEstimatedWork) {
  const SensorCloud cloud = randomCloud(test::kSeed + 6, 0.01, 1.0);
  const ProfileGroups groups = groupByProfile(cloud);
  const auto tree = emptyTree(atResolution(0.01));
  const TileOwners owners(cloud, groups, *tree, 12, -1.0, 3, 0);
  ASSERT_TRUE(owners.estimated());
  const auto& work = owners.estimatedWork();
  ASSERT_EQ(work.size(), 3u);
  const double most = *std::max_element(work.begin(), work.end());
  const double least = *std::min_element(work.begin(), work.end());
  EXPECT_GT(least, 0.0);
  EXPECT_LT(most, 1.2 * least);
  // Every rank sees the same owners; each point's tile has one, and rank 0 keeps its own.
  const TileOwners other(cloud, groups, *tree, 12, -1.0, 3, 2);
  for (const Eigen::Vector3f& p : cloud.points) {
    const std::uint64_t code = packKey(tree->coordToKey(octomap::point3d(p.x(), p.y(), p.z()))) >>
                               (1 + 3 * (kMaxTileDepth - 12));
    EXPECT_EQ(owners.owner(code), other.owner(code));
    EXPECT_EQ(owners.keep(code), owners.owner(code) == 0);
  }
}

TEST(TiledInsert, RejectsATileDepthOutOfRange) {
  for (const int depth : {-2, 17}) {
    OctomapOptions o;
    o.tile_depth = depth;
    try {
      o.validate();
      ADD_FAILURE() << depth;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.where().key, "tile_depth");
    }
  }
}

}  // namespace
}  // namespace cellmap
