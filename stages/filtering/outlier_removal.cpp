#include "stages/filtering/outlier_removal.hpp"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "pipeline/core/error.hpp"
#include "pipeline/core/parallel_for.hpp"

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

/// Runs search(i, worker) for every point i in [0, n) in chunks on one worker per core
/// (parallelFor; worker < searchWorkers()): the kd-tree's searches are const and independent, so
/// the results are those of one loop. The calling thread (worker 0) reports `progress` as the
/// chunks complete.
std::size_t searchWorkers() { return std::max(1u, std::thread::hardware_concurrency()); }
template <class Search>
void searchAll(std::size_t n, const ProgressCallback& progress, const Search& search) {
  constexpr std::size_t kChunk = 2048;
  std::atomic<std::size_t> done{0};
  ProgressTicker ticker(progress, n, "points");
  std::size_t reported = 0;
  parallelFor(searchWorkers(), (n + kChunk - 1) / kChunk, [&](std::size_t c, std::size_t worker) {
    const std::size_t end = std::min(n, (c + 1) * kChunk);
    for (std::size_t i = c * kChunk; i < end; ++i) search(i, worker);
    done += end - c * kChunk;
    if (worker == 0) {
      const std::size_t now = done;
      ticker.tick(now - reported);
      reported = now;
    }
  });
  if (done > reported) ticker.tick(done - reported);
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
    const std::size_t workers = searchWorkers();
    std::vector<pcl::Indices> nn_indices(workers, pcl::Indices(static_cast<std::size_t>(k)));
    std::vector<std::vector<float>> nn_dists(workers,
                                             std::vector<float>(static_cast<std::size_t>(k)));
    std::vector<float> distances(cloud.size(), 0.0f);
    std::vector<char> found(cloud.size(), 0);
    searchAll(cloud.size(), progress, [&](std::size_t i, std::size_t w) {
      if (tree.nearestKSearch(static_cast<pcl::index_t>(i), k, nn_indices[w], nn_dists[w]) == 0)
        return;
      double sum = 0.0;
      for (std::size_t j = 1; j < static_cast<std::size_t>(k); ++j)
        sum += std::sqrt(static_cast<double>(nn_dists[w][j]));
      distances[i] = static_cast<float>(sum / options.mean_k);
      found[i] = 1;
    });
    std::size_t valid = 0;
    for (const char f : found) valid += static_cast<std::size_t>(f);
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
    const std::size_t workers = searchWorkers();
    std::vector<pcl::Indices> nn_indices(workers, pcl::Indices(static_cast<std::size_t>(k)));
    std::vector<std::vector<float>> nn_dists(workers,
                                             std::vector<float>(static_cast<std::size_t>(k)));
    // std::vector<bool> packs bits: threads must not write neighbouring entries of it.
    std::vector<char> kept(cloud.size(), 0);
    searchAll(cloud.size(), progress, [&](std::size_t i, std::size_t w) {
      const int n =
          tree.nearestKSearch(static_cast<pcl::index_t>(i), k, nn_indices[w], nn_dists[w]);
      kept[i] = n == k && !(max_squared < nn_dists[w][static_cast<std::size_t>(n - 1)]);
    });
    for (std::size_t i = 0; i < cloud.size(); ++i) keep[i] = kept[i] != 0;
  });
}

}  // namespace cellmap
