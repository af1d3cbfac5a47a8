#pragma once
/// Keeping the points inside (or outside) an axis-aligned box of the world frame.
#include <Eigen/Core>
#include <cstddef>

#include "pipeline/core/sensor_cloud.hpp"

namespace cellmap {

/// Options of cropBox().
struct CropBoxOptions {
  /// Lower corner of the box in the world frame, m (inclusive).
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-1.0);
  /// Upper corner of the box in the world frame, m (inclusive); min <= max on every axis.
  Eigen::Vector3d max = Eigen::Vector3d::Constant(1.0);
  /// false: keep the points inside the box; true: keep the points outside it.
  bool negative = false;

  /// Throws ConfigError naming `min`/`max` if a corner is not finite or min > max on an axis.
  void validate() const;
};

/// The cropped cloud and its counts.
struct CropBoxResult {
  SensorCloud cloud;            ///< the kept points, in input order; profiles and passes as input
  std::size_t points_in = 0;    ///< input points
  std::size_t points_kept = 0;  ///< points in `cloud`
  std::size_t points_removed = 0;  ///< points_in - points_kept
};

/// Keeps the points p with min <= p <= max on every axis (or the others when negative), with their
/// profile (and so their sensor origin) and intensity.
[[nodiscard]] CropBoxResult cropBox(const SensorCloud& cloud, const CropBoxOptions& options);

}  // namespace cellmap
