#pragma once
/// Building an OctoMap from a SensorCloud: every profile is one scan, inserted from its own sensor
/// origin, so the rays mark the space between the sensor and the surface free.
#include <octomap/OcTree.h>

#include <cstddef>
#include <functional>
#include <memory>

#include "pipeline/core/sensor_cloud.hpp"

namespace cellmap {

/// Options of buildOctree(). Probabilities are OctoMap's sensor model.
struct OctomapOptions {
  /// Leaf voxel edge, m (> 0); the paper's maps use 3.2 mm.
  double resolution_m = 0.0032;
  /// Rays longer than this are cut here, their end not marked occupied; m, <= 0: unlimited.
  double max_range_m = -1.0;
  /// Occupancy probability of a hit voxel update, in (0.5, 1).
  double prob_hit = 0.7;
  /// Occupancy probability of a traversed voxel update, in (0, 0.5).
  double prob_miss = 0.4;
  /// Lower clamping bound of a voxel's probability, in (0, clamping_max).
  double clamping_min = 0.1192;
  /// Upper clamping bound of a voxel's probability, in (clamping_min, 1).
  double clamping_max = 0.971;
  /// Probability above which a voxel counts as occupied, in (0, 1).
  double occupancy_threshold = 0.5;
  /// Update inner nodes only once at the end (OctoMap's lazy_eval) instead of after every
  /// profile: the same tree, log-odds and file bytes (tested), in about half the time.
  bool lazy_eval = true;
  /// Insert one ray per distinct end voxel of a profile (OctoMap's discretize): faster when many
  /// points of a profile share a voxel, at the cost of counting them as one hit.
  bool discretize = false;
  /// Collapse nodes whose eight children are equal leaves at the end. Without lazy_eval OctoMap
  /// already prunes while inserting, so this only matters together with lazy_eval.
  bool prune = true;

  /// Throws ConfigError naming the member if a value is out of range.
  void validate() const;
};

/// Counts of one build.
struct OctomapInsertStats {
  std::size_t profiles_inserted = 0;    ///< profiles with at least one point (one scan each)
  std::size_t profiles_empty = 0;       ///< profiles of the cloud without points (skipped)
  std::size_t points_inserted = 0;      ///< points (ray ends) inserted
  std::size_t points_beyond_range = 0;  ///< points farther than max_range_m from their origin
  double seconds = 0.0;                 ///< wall time of insertion and the final update
  double points_per_second = 0.0;       ///< points_inserted / seconds
};

/// The map and how it was made.
struct OctomapResult {
  std::unique_ptr<octomap::OcTree> tree;  ///< inner occupancy up to date
  OctomapInsertStats stats;
};

/// Throws ConfigError at `resolution` if the cloud or a sensor origin lies beyond the reach of
/// OctoMap's keys at that resolution (+-resolution * 2^15 around the world origin).
void checkKeyRange(const SensorCloud& cloud, double resolution_m);

/// Called after each profile with the number done and the total.
using OctomapProgress = std::function<void(std::size_t profiles_done, std::size_t profiles_total)>;

/// Builds the OcTree: the points are grouped by their profile (in profile index order, contiguous
/// or not), and each group is inserted with insertPointCloud(points, profile origin, max range),
/// i.e. ray casting from the profile's own sensor origin. Ends with updateInnerOccupancy() and,
/// when options.prune, prune(). Throws ConfigError for bad options, Error for an inconsistent
/// cloud or a non-finite origin.
[[nodiscard]] OctomapResult buildOctree(const SensorCloud& cloud,
                                        const OctomapOptions& options = {},
                                        const OctomapProgress& progress = {});

}  // namespace cellmap
