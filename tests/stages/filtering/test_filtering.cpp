#include <gtest/gtest.h>

#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <array>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "pipeline/core/error.hpp"
#include "stages/filtering/crop_box.hpp"
#include "stages/filtering/voxel_grid.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

/// A cloud of `n_profiles` profiles, each from its own origin, with random points in a cube.
SensorCloud randomCloud(std::size_t n_points, std::size_t n_profiles, double extent, bool intensity,
                        unsigned seed = test::kSeed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  SensorCloud cloud;
  cloud.passes = {"a", "b"};
  for (std::size_t p = 0; p < n_profiles; ++p) {
    ProfileInfo info;
    info.pass = static_cast<std::uint32_t>(p % 2);
    info.index = static_cast<std::uint32_t>(p);
    info.T_world_sensor.translation() = Eigen::Vector3d(0.1 * static_cast<double>(p), -1.0, 2.0);
    cloud.profiles.push_back(info);
  }
  std::uniform_int_distribution<std::uint32_t> profile(0,
                                                       static_cast<std::uint32_t>(n_profiles - 1));
  for (std::size_t i = 0; i < n_points; ++i) {
    cloud.push(Eigen::Vector3f(static_cast<float>(u(rng)), static_cast<float>(u(rng)),
                               static_cast<float>(u(rng))),
               profile(rng));
    if (intensity) cloud.intensity.push_back(static_cast<float>(i % 100));
  }
  return cloud;
}

using Key = std::array<std::int64_t, 3>;

/// The voxel of a point, computed like PCL (float product with the float inverse leaf).
Key voxelOf(const Eigen::Vector3f& p, double leaf) {
  const float inv = 1.0f / static_cast<float>(leaf);
  return {static_cast<std::int64_t>(std::floor(p.x() * inv)),
          static_cast<std::int64_t>(std::floor(p.y() * inv)),
          static_cast<std::int64_t>(std::floor(p.z() * inv))};
}

TEST(CropBox, KeepsExactlyTheInsidePointsWithTheirOrigins) {
  const SensorCloud cloud = randomCloud(2000, 7, 1.0, true);
  CropBoxOptions options;
  options.min = Eigen::Vector3d(-0.5, -0.2, 0.0);
  options.max = Eigen::Vector3d(0.3, 0.6, 0.9);
  const CropBoxResult inside = cropBox(cloud, options);
  options.negative = true;
  const CropBoxResult outside = cropBox(cloud, options);

  std::size_t expected = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    const bool in =
        (p.array() >= options.min.array()).all() && (p.array() <= options.max.array()).all();
    if (!in) continue;
    ++expected;
    ASSERT_LT(j, inside.cloud.size());
    EXPECT_EQ(inside.cloud.points[j], cloud.points[i]);
    EXPECT_EQ(inside.cloud.profile[j], cloud.profile[i]);
    EXPECT_EQ(inside.cloud.origin(j), cloud.origin(i));
    EXPECT_EQ(inside.cloud.intensity[j], cloud.intensity[i]);
    ++j;
  }
  EXPECT_GT(expected, 0u);
  EXPECT_EQ(inside.cloud.size(), expected);
  EXPECT_EQ(inside.points_kept, expected);
  EXPECT_EQ(inside.points_in, cloud.size());
  EXPECT_EQ(inside.points_removed, cloud.size() - expected);
  EXPECT_EQ(outside.points_kept, cloud.size() - expected);
  EXPECT_EQ(inside.cloud.profiles.size(), cloud.profiles.size());
  EXPECT_EQ(inside.cloud.passes, cloud.passes);
  checkConsistent(inside.cloud);
  checkConsistent(outside.cloud);
}

TEST(CropBox, BoundsAreInclusive) {
  SensorCloud cloud;
  cloud.passes = {"p"};
  cloud.profiles.resize(1);
  for (const float x : {-1.0f, -0.5f, 0.0f, 0.5f, 1.0f}) cloud.push({x, 0.0f, 0.0f}, 0);
  CropBoxOptions options;
  options.min = Eigen::Vector3d(-0.5, 0.0, 0.0);
  options.max = Eigen::Vector3d(0.5, 0.0, 0.0);
  EXPECT_EQ(cropBox(cloud, options).points_kept, 3u);
}

TEST(CropBox, RejectsBadBox) {
  const SensorCloud cloud = randomCloud(10, 1, 1.0, false);
  CropBoxOptions options;
  options.min = Eigen::Vector3d(0.0, 1.0, 0.0);
  options.max = Eigen::Vector3d(1.0, 0.5, 1.0);
  try {
    (void)cropBox(cloud, options);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().key, "min");
    EXPECT_NE(std::string(e.what()).find("axis y"), std::string::npos) << e.what();
  }
}

/// The voxel-grid contract: one output point per occupied voxel, at the centroid of its points;
/// the origin is that of the input point of the voxel nearest to the centroid; output ordered by
/// profile.
void expectVoxelContract(const SensorCloud& cloud, const VoxelGridResult& result, double leaf,
                         std::size_t min_points = 1) {
  struct Voxel {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double intensity = 0.0;
    std::vector<std::size_t> points;
  };
  std::map<Key, Voxel> voxels;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    Voxel& v = voxels[voxelOf(cloud.points[i], leaf)];
    v.sum += cloud.points[i].cast<double>();
    if (cloud.hasIntensity()) v.intensity += cloud.intensity[i];
    v.points.push_back(i);
  }
  std::size_t kept = 0;
  std::size_t dropped_points = 0;
  for (const auto& [key, v] : voxels) {
    if (v.points.size() >= min_points)
      ++kept;
    else
      dropped_points += v.points.size();
  }
  EXPECT_EQ(result.voxels_occupied, voxels.size());
  EXPECT_EQ(result.voxels_kept, kept);
  EXPECT_EQ(result.points_in_dropped_voxels, dropped_points);
  ASSERT_EQ(result.cloud.size(), kept);
  checkConsistent(result.cloud);
  EXPECT_EQ(result.cloud.hasIntensity(), cloud.hasIntensity());

  std::set<Key> seen;
  for (std::size_t j = 0; j < result.cloud.size(); ++j) {
    if (j > 0) {
      EXPECT_LE(result.cloud.profile[j - 1], result.cloud.profile[j]) << "not ordered by profile";
    }
    const Eigen::Vector3f& c = result.cloud.points[j];
    // Points are generated away from voxel faces, so the centroid is inside its voxel.
    const Key key = voxelOf(c, leaf);
    ASSERT_TRUE(voxels.count(key)) << "output " << j << " is in no occupied voxel";
    EXPECT_TRUE(seen.insert(key).second) << "two outputs in one voxel";
    const Voxel& v = voxels.at(key);
    const double n = static_cast<double>(v.points.size());
    EXPECT_LT((c.cast<double>() - v.sum / n).norm(), 1e-5);
    if (cloud.hasIntensity()) {
      EXPECT_NEAR(result.cloud.intensity[j], v.intensity / n, 1e-3);
    }
    // The origin is the one of the point nearest to the centroid, which lies in this voxel.
    std::size_t nearest = v.points.front();
    for (const auto i : v.points)
      if ((cloud.points[i] - c).squaredNorm() < (cloud.points[nearest] - c).squaredNorm())
        nearest = i;
    EXPECT_EQ(result.cloud.profile[j], cloud.profile[nearest]);
    EXPECT_EQ(result.cloud.origin(j), cloud.origin(nearest));
  }
}

/// Points near voxel centres (never within 10 % of a face), several per voxel, random profiles.
SensorCloud clusteredCloud(double leaf, int cells, int per_voxel_max, bool intensity) {
  std::mt19937 rng(test::kSeed);
  std::uniform_int_distribution<int> cell(-cells, cells);
  std::uniform_int_distribution<int> count(1, per_voxel_max);
  std::uniform_real_distribution<double> jitter(-0.4, 0.4);
  SensorCloud cloud;
  cloud.passes = {"p"};
  for (int p = 0; p < 9; ++p) {
    ProfileInfo info;
    info.index = static_cast<std::uint32_t>(p);
    info.T_world_sensor.translation() = Eigen::Vector3d(p, 0.5 * p, 3.0);
    cloud.profiles.push_back(info);
  }
  std::uniform_int_distribution<std::uint32_t> profile(0, 8);
  for (int v = 0; v < 400; ++v) {
    const Eigen::Vector3d centre =
        (Eigen::Vector3d(cell(rng), cell(rng), cell(rng)) + Eigen::Vector3d::Constant(0.5)) * leaf;
    const int n = count(rng);
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d p =
          centre + leaf * Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
      cloud.push(p.cast<float>(), profile(rng));
      if (intensity) cloud.intensity.push_back(static_cast<float>(k));
    }
  }
  return cloud;
}

TEST(VoxelGrid, OnePointPerVoxelWithAnOriginFromThatVoxel) {
  const double leaf = 0.01;
  const SensorCloud cloud = clusteredCloud(leaf, 20, 6, true);
  VoxelGridOptions options;
  options.leaf_size_m = leaf;
  const VoxelGridResult result = voxelGrid(cloud, options);
  EXPECT_EQ(result.points_in, cloud.size());
  EXPECT_EQ(result.blocks, 1u);
  expectVoxelContract(cloud, result, leaf);
}

TEST(VoxelGrid, WithoutIntensityAndWithMinimumPoints) {
  const double leaf = 0.02;
  const SensorCloud cloud = clusteredCloud(leaf, 10, 5, false);
  VoxelGridOptions options;
  options.leaf_size_m = leaf;
  options.min_points_per_voxel = 3;
  const VoxelGridResult result = voxelGrid(cloud, options);
  EXPECT_GT(result.points_in_dropped_voxels, 0u);
  expectVoxelContract(cloud, result, leaf, 3);
}

TEST(VoxelGrid, SplitsWhenPclIndicesWouldOverflow) {
  // 0.1 mm voxels over 100 m: 10^18 voxels in one grid, far beyond PCL's 32-bit index.
  const double leaf = 0.0001;
  SensorCloud cloud = clusteredCloud(leaf, 5, 3, true);
  for (std::size_t i = 0; i < cloud.size(); i += 3)
    cloud.points[i] += Eigen::Vector3f(100.0f, 60.0f, -30.0f);
  // Points were jittered around voxel centres in double; shifting in float may move one across a
  // face, so compare with the same float voxels as PCL.
  VoxelGridOptions options;
  options.leaf_size_m = leaf;
  const VoxelGridResult result = voxelGrid(cloud, options);
  EXPECT_GT(result.blocks, 1u);
  EXPECT_GT(result.cloud.size(), 0u);
  EXPECT_EQ(result.voxels_kept, result.cloud.size());
  std::set<Key> voxels;
  for (const auto& p : cloud.points) voxels.insert(voxelOf(p, leaf));
  EXPECT_EQ(result.cloud.size(), voxels.size());
  for (std::size_t j = 1; j < result.cloud.size(); ++j)
    EXPECT_LE(result.cloud.profile[j - 1], result.cloud.profile[j]);
}

TEST(VoxelGrid, RejectsBadOptionsAndFarPoints) {
  const SensorCloud cloud = randomCloud(10, 2, 1.0, false);
  VoxelGridOptions options;
  options.leaf_size_m = 0.0;
  EXPECT_THROW((void)voxelGrid(cloud, options), ConfigError);
  options.leaf_size_m = 0.01;
  options.min_points_per_voxel = 0;
  EXPECT_THROW((void)voxelGrid(cloud, options), ConfigError);
  SensorCloud far = cloud;
  far.points[3] = Eigen::Vector3f(1e6f, 0.0f, 0.0f);
  options.min_points_per_voxel = 1;
  options.leaf_size_m = 0.001;
  try {
    (void)voxelGrid(far, options);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("larger leaf"), std::string::npos) << e.what();
  }
}

TEST(VoxelGrid, EmptyCloud) {
  SensorCloud cloud;
  cloud.passes = {"p"};
  const VoxelGridResult result = voxelGrid(cloud, VoxelGridOptions{});
  EXPECT_TRUE(result.cloud.empty());
  EXPECT_EQ(result.cloud.passes, cloud.passes);
}

/// A real line-laser cloud (openlmd robscan, metres): crop to half of it, voxelize, and check the
/// counts agree with each other and with an independent voxel count.
TEST(FilteringOnRealData, OpenLmdLineScan) {
  CELLMAP_REQUIRE_SHARED_DATA(dir, "openlmd_robot_linescan");
  pcl::PointCloud<pcl::PointXYZ> pcd;
  ASSERT_EQ(pcl::io::loadPCDFile(dir / "downsampled.pcd", pcd), 0);
  ASSERT_EQ(pcd.size(), 74983u);
  // No per-profile data: group the points into pseudo-profiles along x (the scan direction is
  // unknown; any grouping will do for the origin bookkeeping), all seen from above.
  SensorCloud cloud;
  cloud.passes = {"robscan"};
  for (int p = 0; p < 50; ++p) {
    ProfileInfo info;
    info.index = static_cast<std::uint32_t>(p);
    info.T_world_sensor.translation() = Eigen::Vector3d(0.06 + 0.0032 * p, 0.05, 0.4);
    cloud.profiles.push_back(info);
  }
  for (const auto& q : pcd) {
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) continue;
    const int p = std::clamp(static_cast<int>((q.x - 0.057f) / 0.0032f), 0, 49);
    cloud.push({q.x, q.y, q.z}, static_cast<std::uint32_t>(p));
  }
  CropBoxOptions crop;
  crop.min = Eigen::Vector3d(0.05, -0.02, -0.03);
  crop.max = Eigen::Vector3d(0.137, 0.13, 0.1);
  const CropBoxResult cropped = cropBox(cloud, crop);
  EXPECT_EQ(cropped.points_kept + cropped.points_removed, cloud.size());
  EXPECT_GT(cropped.points_kept, 10000u);
  EXPECT_GT(cropped.points_removed, 10000u);
  for (const auto& p : cropped.cloud.points) EXPECT_LE(p.x(), 0.137f);

  VoxelGridOptions voxel;
  voxel.leaf_size_m = 0.002;
  const VoxelGridResult grid = voxelGrid(cropped.cloud, voxel);
  std::set<Key> voxels;
  for (const auto& p : cropped.cloud.points) voxels.insert(voxelOf(p, voxel.leaf_size_m));
  EXPECT_EQ(grid.voxels_occupied, voxels.size());
  EXPECT_EQ(grid.cloud.size(), voxels.size());
  EXPECT_LT(grid.cloud.size(), cropped.cloud.size());
  for (std::size_t j = 1; j < grid.cloud.size(); ++j)
    ASSERT_LE(grid.cloud.profile[j - 1], grid.cloud.profile[j]);
  // Every output's origin belongs to a profile that had points in the output's voxel.
  std::map<Key, std::set<std::uint32_t>> profiles_in;
  for (std::size_t i = 0; i < cropped.cloud.size(); ++i)
    profiles_in[voxelOf(cropped.cloud.points[i], voxel.leaf_size_m)].insert(
        cropped.cloud.profile[i]);
  std::size_t outside_own_voxel = 0;
  for (std::size_t j = 0; j < grid.cloud.size(); ++j) {
    const auto it = profiles_in.find(voxelOf(grid.cloud.points[j], voxel.leaf_size_m));
    if (it == profiles_in.end()) {
      ++outside_own_voxel;  // a centroid rounding onto a face: allowed, but must be rare
      continue;
    }
    EXPECT_TRUE(it->second.count(grid.cloud.profile[j]));
  }
  EXPECT_LT(outside_own_voxel, grid.cloud.size() / 1000 + 1);
}

}  // namespace
}  // namespace cellmap
