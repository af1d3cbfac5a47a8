#include "stages/filtering/outlier_removal.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <string>

#include "pipeline/core/error.hpp"

namespace cellmap {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const SensorCloud& cloud) {
  auto out = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  out->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite())
      throw Error("outlier removal: point " + std::to_string(i) + " is not finite");
    (*out)[i] = pcl::PointXYZ(p.x(), p.y(), p.z());
  }
  out->width = static_cast<std::uint32_t>(cloud.size());
  out->height = 1;
  out->is_dense = true;
  return out;
}

/// The points `decide(tree, keep)` keeps, their neighbours searched in a kd-tree built as PCL's
/// filters build it (unsorted); an empty cloud stays empty.
using KdTree = pcl::search::KdTree<pcl::PointXYZ>;
template <class Decide>
OutlierRemovalResult keepDecided(const SensorCloud& cloud, Decide&& decide) {
  checkConsistent(cloud);
  OutlierRemovalResult result;
  if (cloud.empty()) {
    result.cloud = cloud;
    return result;
  }
  const auto points = toPcl(cloud);
  KdTree tree(false);
  tree.setInputCloud(points);
  std::vector<bool> keep(cloud.size(), false);
  decide(tree, keep);
  result.cloud = selectPoints(cloud, keep);
  result.points_removed = cloud.size() - result.cloud.size();
  return result;
}

}  // namespace

void StatisticalOutlierOptions::validate() const {
  if (mean_k < 1)
    throw ConfigError("must be >= 1, got " + std::to_string(mean_k), Location{{}, {}, "mean_k"});
  if (!(std::isfinite(stddev_mul) && stddev_mul > 0.0))
    throw ConfigError("must be > 0, got " + std::to_string(stddev_mul),
                      Location{{}, {}, "stddev_mul"});
}

void RadiusOutlierOptions::validate() const {
  if (!(std::isfinite(radius_m) && radius_m > 0.0))
    throw ConfigError("must be > 0, got " + std::to_string(radius_m), Location{{}, {}, "radius"});
  if (min_neighbours < 1)
    throw ConfigError("must be >= 1, got " + std::to_string(min_neighbours),
                      Location{{}, {}, "min_neighbours"});
}

OutlierRemovalResult statisticalOutlierRemoval(const SensorCloud& cloud,
                                               const StatisticalOutlierOptions& options,
                                               const ProgressCallback& progress) {
  options.validate();
  // pcl::StatisticalOutlierRemoval's two passes, written out so that the neighbour searches,
  // nearly all of its time, can report progress (PCL's filter has no callback). The arithmetic
  // is PCL's, to the bit: a test compares the kept points with PCL's filter.
  return keepDecided(cloud, [&](const KdTree& tree, std::vector<bool>& keep) {
    const int k = options.mean_k + 1;  // the point itself is its nearest neighbour
    pcl::Indices nn_indices(static_cast<std::size_t>(k));
    std::vector<float> nn_dists(static_cast<std::size_t>(k));
    std::vector<float> distances(cloud.size(), 0.0f);
    std::size_t valid = 0;
    ProgressTicker ticker(progress, cloud.size(), "points");
    for (std::size_t i = 0; i < cloud.size(); ++i, ticker.tick()) {
      if (tree.nearestKSearch(static_cast<pcl::index_t>(i), k, nn_indices, nn_dists) == 0) continue;
      double sum = 0.0;
      for (std::size_t j = 1; j < static_cast<std::size_t>(k); ++j)
        sum += std::sqrt(static_cast<double>(nn_dists[j]));
      distances[i] = static_cast<float>(sum / options.mean_k);
      ++valid;
    }
    double sum = 0.0, sq_sum = 0.0;
    for (const float d : distances) {
      sum += d;
      sq_sum += d * d;
    }
    const double n = static_cast<double>(valid);
    const double mean = sum / n;
    const double stddev = std::sqrt((sq_sum - sum * sum / n) / (n - 1.0));
    const double threshold = mean + options.stddev_mul * stddev;
    for (std::size_t i = 0; i < cloud.size(); ++i) keep[i] = !(distances[i] > threshold);
  });
}

OutlierRemovalResult radiusOutlierRemoval(const SensorCloud& cloud,
                                          const RadiusOutlierOptions& options,
                                          const ProgressCallback& progress) {
  options.validate();
  // pcl::RadiusOutlierRemoval on a dense cloud, written out for progress as the statistical
  // filter above: PCL counts the point itself among its neighbours, so a point is kept iff its
  // min_neighbours + 1 nearest lie within the radius (the last, farthest, decides).
  return keepDecided(cloud, [&](const KdTree& tree, std::vector<bool>& keep) {
    const int k = options.min_neighbours + 1;
    const double max_squared = options.radius_m * options.radius_m;
    pcl::Indices nn_indices(static_cast<std::size_t>(k));
    std::vector<float> nn_dists(static_cast<std::size_t>(k));
    ProgressTicker ticker(progress, cloud.size(), "points");
    for (std::size_t i = 0; i < cloud.size(); ++i, ticker.tick()) {
      const int found = tree.nearestKSearch(static_cast<pcl::index_t>(i), k, nn_indices, nn_dists);
      keep[i] = found == k && !(max_squared < nn_dists[static_cast<std::size_t>(found - 1)]);
    }
  });
}

}  // namespace cellmap
