#pragma once
/// Voxel-grid downsampling that keeps rays: one point per occupied voxel (the centroid of its
/// points, intensity averaged), and each output point keeps a sensor origin, so mapping can still
/// cast its ray.
#include <cstddef>

#include "pipeline/core/progress_callback.hpp"
#include "pipeline/core/sensor_cloud.hpp"

namespace cellmap {

/// Options of voxelGrid().
struct VoxelGridOptions {
  /// Edge of a cubic voxel, m (> 0). Voxels are aligned to the world origin: voxel (i, j, k)
  /// holds the points with floor(p / leaf_size_m) = (i, j, k).
  double leaf_size_m = 0.001;
  /// Voxels with fewer points are dropped (>= 1; 1 keeps every occupied voxel).
  std::size_t min_points_per_voxel = 1;

  /// Throws ConfigError naming the member if a value is out of range.
  void validate() const;
};

/// The downsampled cloud and its counts.
struct VoxelGridResult {
  /// One point per kept voxel, ordered by profile index (stable); passes and profiles as input.
  SensorCloud cloud;
  std::size_t points_in = 0;        ///< input points
  std::size_t voxels_occupied = 0;  ///< voxels holding at least one input point
  std::size_t voxels_kept = 0;      ///< voxels with >= min_points_per_voxel points (= output size)
  std::size_t points_in_dropped_voxels = 0;  ///< input points of the voxels that were dropped
  std::size_t blocks = 0;  ///< pieces the grid was split into to stay within PCL's index range
};

/// Downsamples with pcl::VoxelGrid (centroid per voxel). The output point of a voxel takes the
/// profile (sensor origin) of the input point of that voxel nearest to the centroid (the first of
/// them on a tie), so its ray ends where the data is. A grid with more voxels than PCL's 32-bit
/// index allows (a small leaf over a large extent) is split into blocks along voxel boundaries,
/// which gives the same result as one grid. Throws ConfigError for bad options and Error if a point
/// is not finite or lies so far out that its voxel index cannot be represented exactly (2^24 voxels
/// from the origin).
/// `progress` counts each point three times: its voxel key, its voxel's grouping, PCL's filter.
[[nodiscard]] VoxelGridResult voxelGrid(const SensorCloud& cloud, const VoxelGridOptions& options,
                                        const ProgressCallback& progress = {});

}  // namespace cellmap
