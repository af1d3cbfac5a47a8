// map.endpoints' algorithm: the points' own voxels, occupied, nothing free; the tree equals
// per-profile insertion of the end voxels alone.
#include <gtest/gtest.h>

#include <random>

#include "pipeline/core/error.hpp"
#include "stages/mapping/endpoint_insert.hpp"
#include "stages/mapping/octree_compare.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

/// Profiles over a small patch, many of them hitting the same voxels (so counts clamp), some
/// points far from their sensor, one empty profile.
SensorCloud patchCloud() {
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  SensorCloud cloud;
  cloud.passes = {"p"};
  for (int k = 0; k < 40; ++k) {
    ProfileInfo info;
    info.T_world_sensor.translation() = Eigen::Vector3d(0.002 * k, 0.0, 0.4);
    cloud.profiles.push_back(info);
    if (k == 7) continue;
    for (int i = 0; i < 200; ++i) {
      const float z = i % 50 == 0 ? -0.5f : 0.02f * u(rng);
      cloud.push(Eigen::Vector3f(u(rng), 0.3f * u(rng), z), static_cast<std::uint32_t>(k));
    }
  }
  return cloud;
}

/// What per-profile insertion gives when only the end voxels are updated.
std::unique_ptr<octomap::OcTree> reference(const SensorCloud& cloud, const EndpointOptions& o) {
  auto tree = std::make_unique<octomap::OcTree>(o.resolution_m);
  tree->setProbHit(o.prob_hit);
  tree->setClampingThresMax(o.clamping_max);
  tree->setOccupancyThres(o.occupancy_threshold);
  for (std::size_t p = 0; p < cloud.profiles.size(); ++p) {
    const Eigen::Vector3d so = cloud.profiles[p].origin();
    const octomap::point3d origin(static_cast<float>(so.x()), static_cast<float>(so.y()),
                                  static_cast<float>(so.z()));
    octomap::KeySet ends;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (cloud.profile[i] != p) continue;
      const octomap::point3d q(cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z());
      if (o.max_range_m > 0.0 && (q - origin).norm() > o.max_range_m) continue;
      ends.insert(tree->coordToKey(q));
    }
    for (const auto& key : ends) tree->updateNode(key, true, true);
  }
  tree->updateInnerOccupancy();
  if (o.prune) tree->prune();
  return tree;
}

EndpointOptions options() {
  EndpointOptions o;
  o.resolution_m = 0.005;
  return o;
}

TEST(EndpointInsert, EveryPointsVoxelOccupiedNothingFree) {
  const SensorCloud cloud = patchCloud();
  const OctomapResult r = buildEndpointOctree(cloud, options());
  const octomap::OcTree& tree = *r.tree;
  for (const auto& p : cloud.points) {
    const auto* node = tree.search(p.x(), p.y(), p.z());
    ASSERT_NE(node, nullptr) << p.transpose();
    EXPECT_TRUE(tree.isNodeOccupied(node)) << p.transpose();
  }
  std::size_t leaves = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it, ++leaves)
    EXPECT_TRUE(tree.isNodeOccupied(*it));
  EXPECT_GT(leaves, 1000u);
  // No ray was cast: the air between a sensor and the patch is unknown, not free.
  EXPECT_EQ(tree.search(0.0, 0.0, 0.2), nullptr);
  EXPECT_EQ(r.stats.profiles_inserted, 39u);
  EXPECT_EQ(r.stats.profiles_empty, 1u);
  EXPECT_EQ(r.stats.points_inserted, cloud.size());
  EXPECT_EQ(r.stats.points_beyond_range, 0u);
}

TEST(EndpointInsert, EqualsPerProfileInsertionOfTheEndVoxels) {
  const SensorCloud cloud = patchCloud();
  for (const bool prune : {true, false})
    for (const double max_range : {-1.0, 0.6}) {
      EndpointOptions o = options();
      o.prune = prune;
      o.max_range_m = max_range;
      o.clamping_max = 0.9;  // reached after a few hits
      const OctomapResult r = buildEndpointOctree(cloud, o);
      EXPECT_EQ(octreeDifference(*reference(cloud, o), *r.tree), "")
          << "prune " << prune << ", max_range " << max_range;
    }
}

TEST(EndpointInsert, MaxRangeDropsFarPoints) {
  const SensorCloud cloud = patchCloud();
  EndpointOptions o = options();
  o.max_range_m = 0.6;
  const OctomapResult r = buildEndpointOctree(cloud, o);
  EXPECT_EQ(r.stats.points_beyond_range, 39u * 4u);  // i = 0, 50, 100, 150 of each profile
  for (const auto& p : cloud.points)
    if (p.z() < -0.4f) {
      EXPECT_EQ(r.tree->search(p.x(), p.y(), p.z()), nullptr);
    }
}

TEST(EndpointInsert, RejectsBadOptions) {
  const auto keyOf = [](EndpointOptions o) -> std::string {
    try {
      (void)buildEndpointOctree(patchCloud(), o);
    } catch (const ConfigError& e) {
      return e.where().key;
    }
    return "no error";
  };
  EndpointOptions o = options();
  o.resolution_m = -1.0;
  EXPECT_EQ(keyOf(o), "resolution");
  o = options();
  o.prob_hit = 0.5;
  EXPECT_EQ(keyOf(o), "prob_hit");
  o = options();
  o.clamping_max = 0.4;
  EXPECT_EQ(keyOf(o), "clamping_max");
  o = options();
  o.occupancy_threshold = 0.99;
  EXPECT_EQ(keyOf(o), "occupancy_threshold");
}

}  // namespace
}  // namespace cellmap
