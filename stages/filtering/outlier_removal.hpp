#pragma once
/// Outlier removal by neighbourhood (PCL's StatisticalOutlierRemoval and RadiusOutlierRemoval):
/// every surviving point keeps its profile, and so its sensor origin.
#include <cstddef>

#include "pipeline/core/progress_callback.hpp"
#include "pipeline/core/sensor_cloud.hpp"

namespace cellmap {

/// Options of statisticalOutlierRemoval().
struct StatisticalOutlierOptions {
  /// Neighbours whose mean distance is computed for each point (>= 1).
  int mean_k = 20;
  /// A point is removed when its mean neighbour distance exceeds the cloud's mean of those
  /// distances by more than this many standard deviations (> 0).
  double stddev_mul = 3.0;

  /// Throws ConfigError naming the key if a value is out of range.
  void validate() const;
};

/// Options of radiusOutlierRemoval().
struct RadiusOutlierOptions {
  /// Radius of the neighbourhood, m (> 0).
  double radius_m = 0.003;
  /// A point with fewer other points than this within radius_m is removed (>= 1).
  int min_neighbours = 3;

  /// Throws ConfigError naming the key if a value is out of range.
  void validate() const;
};

/// The kept points and the count removed.
struct OutlierRemovalResult {
  SensorCloud cloud;  ///< the kept points in input order; profiles and passes as input
  std::size_t points_removed = 0;
};

/// pcl::StatisticalOutlierRemoval on the points. Throws ConfigError for bad options and Error
/// for an inconsistent cloud or a non-finite point. `progress` counts the points whose
/// neighbours were searched.
[[nodiscard]] OutlierRemovalResult statisticalOutlierRemoval(
    const SensorCloud& cloud, const StatisticalOutlierOptions& options,
    const ProgressCallback& progress = {});

/// pcl::RadiusOutlierRemoval on the points. Throws as statisticalOutlierRemoval().
[[nodiscard]] OutlierRemovalResult radiusOutlierRemoval(const SensorCloud& cloud,
                                                        const RadiusOutlierOptions& options,
                                                        const ProgressCallback& progress = {});

}  // namespace cellmap
