// buildOctree's parallel method against the stock per-profile insertPointCloud: the same tree,
// node by node and byte by byte, for every option and thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "pipeline/core/error.hpp"
#include "stages/mapping/octomap_insert.hpp"
#include "stages/mapping/octree_compare.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

/// A sensor sweeping back and forth over a floor with a box on it, several passes over the same
/// ground (so profiles overlap, misses and hits of different profiles meet and clamp), a few
/// empty profiles between, and a few far points for max_range. Points are grouped by profile
/// but interleaved in the cloud.
SensorCloud sweepCloud(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  SensorCloud cloud;
  cloud.passes = {"p"};
  const int profiles = 90;
  for (int k = 0; k < profiles; ++k) {
    ProfileInfo info;
    info.index = static_cast<std::uint32_t>(k);
    const double s = std::fmod(0.013 * k, 0.4) - 0.2;  // three passes over the same 0.4 m
    info.T_world_sensor.translation() = Eigen::Vector3d(s, 0.01 * std::sin(0.3 * k), 0.5);
    cloud.profiles.push_back(info);
  }
  for (int k = 0; k < profiles; ++k) {
    if (k % 11 == 5) continue;  // an empty profile: a row without returns
    const Eigen::Vector3d o = cloud.profiles[k].origin();
    for (int i = 0; i < 120; ++i) {
      const float y = -0.25f + 0.5f * static_cast<float>(i) / 120.0f;
      const float x = static_cast<float>(o.x()) + noise(rng);
      const bool on_box = std::abs(x) < 0.08f && std::abs(y) < 0.1f;
      float z = (on_box ? 0.12f : 0.0f) + noise(rng);
      if (i % 29 == 3) z = -0.6f;  // a far return (through a gap)
      cloud.push(Eigen::Vector3f(x, y, z), static_cast<std::uint32_t>(k));
    }
  }
  // Interleave the profiles' points: the build must group them.
  std::vector<std::size_t> perm(cloud.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), rng);
  SensorCloud shuffled = cloud;
  for (std::size_t i = 0; i < perm.size(); ++i) {
    shuffled.points[i] = cloud.points[perm[i]];
    shuffled.profile[i] = cloud.profile[perm[i]];
  }
  return shuffled;
}

OctomapOptions baseOptions() {
  OctomapOptions o;
  o.resolution_m = 0.01;
  return o;
}

std::string differenceOf(const SensorCloud& cloud, OctomapOptions stock, OctomapOptions ours) {
  stock.method = InsertMethod::Stock;
  ours.method = InsertMethod::Parallel;
  const OctomapResult a = buildOctree(cloud, stock);
  const OctomapResult b = buildOctree(cloud, ours);
  EXPECT_EQ(a.stats.profiles_inserted, b.stats.profiles_inserted);
  EXPECT_EQ(a.stats.profiles_empty, b.stats.profiles_empty);
  EXPECT_EQ(a.stats.points_inserted, b.stats.points_inserted);
  EXPECT_EQ(a.stats.points_beyond_range, b.stats.points_beyond_range);
  return octreeDifference(*a.tree, *b.tree);
}

TEST(ParallelInsert, SameTreeAsStockForEveryOption) {
  const SensorCloud cloud = sweepCloud(test::kSeed);
  for (const double max_range : {-1.0, 0.7})
    for (const bool lazy : {true, false})
      for (const bool discretize : {false, true})
        for (const bool prune : {true, false}) {
          OctomapOptions o = baseOptions();
          o.max_range_m = max_range;
          o.lazy_eval = lazy;
          o.discretize = discretize;
          o.prune = prune;
          o.threads = 2;
          EXPECT_EQ(differenceOf(cloud, o, o), "")
              << "max_range " << max_range << ", lazy_eval " << lazy << ", discretize "
              << discretize << ", prune " << prune;
        }
}

TEST(ParallelInsert, SameTreeAsStockWithClampingAboveEvenOdds) {
  // A fresh voxel's first miss is clamped up to clamping_min here: the root's first update too.
  OctomapOptions o = baseOptions();
  o.clamping_min = 0.55;
  o.clamping_max = 0.9;
  o.occupancy_threshold = 0.7;
  o.prob_hit = 0.9;
  o.prob_miss = 0.45;
  EXPECT_EQ(differenceOf(sweepCloud(test::kSeed + 1), o, o), "");
}

TEST(ParallelInsert, ThreadCountsGiveTheSameBytes) {
  const SensorCloud cloud = sweepCloud(test::kSeed + 2);
  OctomapOptions o = baseOptions();
  o.max_range_m = 0.8;
  std::string first;
  for (const int threads : {1, 2, 4, 7}) {
    o.threads = threads;
    const OctomapResult r = buildOctree(cloud, o);
    std::ostringstream bt, ot;
    r.tree->writeBinaryConst(bt);
    r.tree->write(ot);
    if (first.empty()) {
      first = bt.str() + ot.str();
      EXPECT_GT(r.tree->size(), 10000u);
    } else {
      EXPECT_EQ(bt.str() + ot.str(), first) << threads << " threads";
    }
  }
  o.method = InsertMethod::Stock;
  const OctomapResult stock = buildOctree(cloud, o);
  std::ostringstream bt, ot;
  stock.tree->writeBinaryConst(bt);
  stock.tree->write(ot);
  EXPECT_EQ(bt.str() + ot.str(), first) << "stock";
}

TEST(ParallelInsert, ReportsProgressInProfileOrder) {
  const SensorCloud cloud = sweepCloud(test::kSeed);
  OctomapOptions o = baseOptions();
  o.threads = 3;
  std::size_t expected = 1;
  const OctomapResult r = buildOctree(cloud, o, [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(done, expected++);
    EXPECT_EQ(total, cloud.profiles.size());
  });
  EXPECT_EQ(expected, cloud.profiles.size() + 1);
  EXPECT_EQ(r.stats.profiles_empty, 8u);  // k = 5, 16, ..., 82
}

TEST(ParallelInsert, AProgressCallbackThatThrowsStopsTheWorkers) {
  const SensorCloud cloud = sweepCloud(test::kSeed);
  OctomapOptions o = baseOptions();
  o.threads = 4;
  EXPECT_THROW((void)buildOctree(cloud, o,
                                 [](std::size_t done, std::size_t) {
                                   if (done == 10) throw Error("cancelled");
                                 }),
               Error);
}

TEST(ParallelInsert, NonFiniteOriginIsAnErrorBeforeAnything) {
  SensorCloud cloud = sweepCloud(test::kSeed);
  cloud.profiles[40].T_world_sensor.translation().x() = std::nan("");
  for (const InsertMethod method : {InsertMethod::Stock, InsertMethod::Parallel}) {
    OctomapOptions o = baseOptions();
    o.method = method;
    std::size_t calls = 0;
    try {
      (void)buildOctree(cloud, o, [&](std::size_t, std::size_t) { ++calls; });
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("profile 40 has a non-finite sensor origin"),
                std::string::npos)
          << e.what();
    }
    EXPECT_EQ(calls, 0u);
  }
}

TEST(ParallelInsert, RejectsANegativeThreadCount) {
  OctomapOptions o = baseOptions();
  o.threads = -1;
  try {
    (void)buildOctree(sweepCloud(test::kSeed), o);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().key, "threads");
  }
}

}  // namespace
}  // namespace cellmap
