#include "stages/filtering/outlier_removal.hpp"

#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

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

/// Runs a PCL filter for the indices it keeps and selects those points.
template <class Filter>
OutlierRemovalResult keepFiltered(const SensorCloud& cloud, Filter& filter) {
  checkConsistent(cloud);
  OutlierRemovalResult result;
  if (cloud.empty()) {
    result.cloud = cloud;
    return result;
  }
  filter.setInputCloud(toPcl(cloud));
  pcl::Indices kept;
  filter.filter(kept);
  std::vector<bool> keep(cloud.size(), false);
  for (const auto i : kept) keep[static_cast<std::size_t>(i)] = true;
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
                                               const StatisticalOutlierOptions& options) {
  options.validate();
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> filter;
  filter.setMeanK(options.mean_k);
  filter.setStddevMulThresh(options.stddev_mul);
  return keepFiltered(cloud, filter);
}

OutlierRemovalResult radiusOutlierRemoval(const SensorCloud& cloud,
                                          const RadiusOutlierOptions& options) {
  options.validate();
  pcl::RadiusOutlierRemoval<pcl::PointXYZ> filter;
  filter.setRadiusSearch(options.radius_m);
  // PCL counts the point itself among its neighbours and removes it at <= this many.
  filter.setMinNeighborsInRadius(options.min_neighbours);
  return keepFiltered(cloud, filter);
}

}  // namespace cellmap
