#include "stages/filtering/voxel_grid.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <sstream>

#include "pipeline/core/error.hpp"

namespace cellmap {

void VoxelGridOptions::validate() const {
  if (!(leaf_size_m > 0.0) || !std::isfinite(leaf_size_m)) {
    std::ostringstream msg;
    msg << "must be > 0, got " << leaf_size_m;
    throw ConfigError(msg.str(), Location{{}, {}, "leaf_size"});
  }
  if (min_points_per_voxel < 1 || min_points_per_voxel > std::numeric_limits<unsigned>::max())
    throw ConfigError("must be >= 1, got " + std::to_string(min_points_per_voxel),
                      Location{{}, {}, "min_points_per_voxel"});
}

namespace {

using Key = std::array<std::int32_t, 3>;

/// The voxel grid over one cloud: voxel keys computed exactly as pcl::VoxelGrid computes them
/// (float product with the float inverse leaf size, then floor), so a group of points with equal
/// keys is exactly one PCL output point.
class Grid {
 public:
  Grid(const SensorCloud& cloud, const VoxelGridOptions& options, VoxelGridResult& result,
       const ProgressCallback& progress)
      : cloud_(cloud),
        options_(options),
        result_(result),
        ticker_(progress, 3 * static_cast<std::uint64_t>(cloud.size()), "points") {
    const float leaf = static_cast<float>(options.leaf_size_m);
    inverse_leaf_ = 1.0f / leaf;  // as pcl::VoxelGrid::setLeafSize
    keys_.resize(cloud.size());
    constexpr float kLimit = 16777216.0f;  // 2^24: PCL's float index arithmetic is exact below
    for (std::size_t i = 0; i < cloud.size(); ++i, ticker_.tick()) {
      const Eigen::Vector3f& p = cloud.points[i];
      if (!p.allFinite()) throw Error("voxel grid: point " + std::to_string(i) + " is not finite");
      for (int a = 0; a < 3; ++a) {
        const float f = std::floor(p[a] * inverse_leaf_);
        if (!(std::abs(f) < kLimit)) {
          std::ostringstream msg;
          msg << "voxel grid: point " << i << " (" << p.transpose()
              << ") lies more than 2^24 voxels of " << options.leaf_size_m
              << " m from the origin; use a larger leaf size";
          throw Error(msg.str());
        }
        keys_[i][a] = static_cast<std::int32_t>(f);
      }
    }
  }

  /// Filters the points `idx` (all of them on the first call), splitting the block in two along
  /// its longest axis while PCL's voxel count would overflow its 32-bit index.
  void run(std::vector<std::uint32_t> idx) {
    if (idx.empty()) return;
    Key lo = keys_[idx[0]], hi = keys_[idx[0]];
    for (const auto i : idx)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], keys_[i][a]);
        hi[a] = std::max(hi[a], keys_[i][a]);
      }
    std::array<std::int64_t, 3> span{};
    for (int a = 0; a < 3; ++a) span[a] = static_cast<std::int64_t>(hi[a]) - lo[a] + 1;
    // +1 per axis: PCL sizes its check from metric extents, which may exceed the key span by one.
    const double voxels = static_cast<double>(span[0] + 1) * static_cast<double>(span[1] + 1) *
                          static_cast<double>(span[2] + 1);
    if (voxels <= static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
      filterBlock(idx);
      return;
    }
    const int axis = static_cast<int>(std::max_element(span.begin(), span.end()) - span.begin());
    const std::int32_t mid = static_cast<std::int32_t>(lo[axis] + span[axis] / 2);
    std::vector<std::uint32_t> below, above;
    for (const auto i : idx) (keys_[i][axis] < mid ? below : above).push_back(i);
    idx.clear();
    idx.shrink_to_fit();
    run(std::move(below));
    run(std::move(above));
  }

  /// Output in voxel order: centroids, intensities, chosen profiles.
  std::vector<Eigen::Vector3f> points;
  std::vector<float> intensity;
  std::vector<std::uint32_t> profile;

 private:
  template <typename PointT>
  void pclFilter(const std::vector<std::uint32_t>& idx, pcl::PointCloud<PointT>& out) const {
    auto in = std::make_shared<pcl::PointCloud<PointT>>();
    in->resize(idx.size());
    for (std::size_t n = 0; n < idx.size(); ++n) {
      PointT& q = (*in)[n];
      const Eigen::Vector3f& p = cloud_.points[idx[n]];
      q.x = p.x();
      q.y = p.y();
      q.z = p.z();
      if constexpr (std::is_same_v<PointT, pcl::PointXYZI>) q.intensity = cloud_.intensity[idx[n]];
    }
    in->width = static_cast<std::uint32_t>(idx.size());
    in->height = 1;
    in->is_dense = true;  // checked finite above
    pcl::VoxelGrid<PointT> grid;
    const auto leaf = static_cast<float>(options_.leaf_size_m);
    grid.setLeafSize(leaf, leaf, leaf);
    grid.setMinimumPointsNumberPerVoxel(static_cast<unsigned>(options_.min_points_per_voxel));
    grid.setInputCloud(in);
    grid.filter(out);
  }

  void filterBlock(const std::vector<std::uint32_t>& idx) {
    ++result_.blocks;
    // PCL orders its output by the linear voxel index i + j*dx + k*dx*dy, i.e. by (k, j, i).
    std::vector<std::uint32_t> order = idx;
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      const Key& ka = keys_[a];
      const Key& kb = keys_[b];
      if (ka[2] != kb[2]) return ka[2] < kb[2];
      if (ka[1] != kb[1]) return ka[1] < kb[1];
      if (ka[0] != kb[0]) return ka[0] < kb[0];
      return a < b;
    });
    struct Group {
      std::size_t begin, end;
    };
    std::vector<Group> groups;
    for (std::size_t b = 0; b < order.size();) {
      std::size_t e = b + 1;
      while (e < order.size() && keys_[order[e]] == keys_[order[b]]) ++e;
      ++result_.voxels_occupied;
      if (e - b >= options_.min_points_per_voxel)
        groups.push_back({b, e});
      else
        result_.points_in_dropped_voxels += e - b;
      b = e;
    }
    ticker_.tick(idx.size());

    std::vector<Eigen::Vector3f> centroids;
    if (cloud_.hasIntensity()) {
      pcl::PointCloud<pcl::PointXYZI> out;
      pclFilter(idx, out);
      checkSize(out.size(), groups.size());
      for (const auto& q : out) {
        centroids.emplace_back(q.x, q.y, q.z);
        intensity.push_back(q.intensity);
      }
    } else {
      pcl::PointCloud<pcl::PointXYZ> out;
      pclFilter(idx, out);
      checkSize(out.size(), groups.size());
      for (const auto& q : out) centroids.emplace_back(q.x, q.y, q.z);
    }
    ticker_.tick(idx.size());

    for (std::size_t g = 0; g < groups.size(); ++g) {
      const Eigen::Vector3f& c = centroids[g];
      std::uint32_t best = order[groups[g].begin];
      float best_d2 = std::numeric_limits<float>::infinity();
      for (std::size_t n = groups[g].begin; n < groups[g].end; ++n) {
        const float d2 = (cloud_.points[order[n]] - c).squaredNorm();
        if (d2 < best_d2) {
          best_d2 = d2;
          best = order[n];
        }
      }
      points.push_back(c);
      profile.push_back(cloud_.profile[best]);
    }
  }

  static void checkSize(std::size_t pcl_size, std::size_t groups) {
    if (pcl_size != groups)
      throw Error("voxel grid: PCL's voxel grid returned " + std::to_string(pcl_size) +
                      " points where " + std::to_string(groups) +
                      " voxels were expected: a bug in cellmap, please report it",
                  {}, Exit::Internal);
  }

  const SensorCloud& cloud_;
  const VoxelGridOptions& options_;
  VoxelGridResult& result_;
  ProgressTicker ticker_;
  float inverse_leaf_ = 1.0f;
  std::vector<Key> keys_;
};

}  // namespace

VoxelGridResult voxelGrid(const SensorCloud& cloud, const VoxelGridOptions& options,
                          const ProgressCallback& progress) {
  options.validate();
  checkConsistent(cloud);
  VoxelGridResult result;
  result.points_in = cloud.size();
  result.cloud.passes = cloud.passes;
  result.cloud.origins = cloud.origins;
  result.cloud.profiles = cloud.profiles;
  if (cloud.empty()) return result;
  if (cloud.size() > std::numeric_limits<std::uint32_t>::max())
    throw Error("voxel grid: more than 2^32 points");

  Grid grid(cloud, options, result, progress);
  std::vector<std::uint32_t> all(cloud.size());
  std::iota(all.begin(), all.end(), 0u);
  grid.run(std::move(all));

  // Order by profile (stable), so that mapping can insert profile by profile.
  std::vector<std::uint32_t> order(grid.points.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return grid.profile[a] < grid.profile[b];
  });
  SensorCloud& out = result.cloud;
  out.reserve(order.size());
  if (cloud.hasIntensity()) out.intensity.reserve(order.size());
  for (const auto i : order) {
    out.push(grid.points[i], grid.profile[i]);
    if (cloud.hasIntensity()) out.intensity.push_back(grid.intensity[i]);
  }
  result.voxels_kept = out.size();
  return result;
}

}  // namespace cellmap
