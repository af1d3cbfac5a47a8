#pragma once
/// An occupancy map of the scanned surface alone: every point marks its own voxel occupied, no
/// ray is cast, no free space is carved. Over a hundred times faster than ray casting (see
/// tools/bench/insert), for users who need only the obstacles. The map knows nothing about free
/// space: a voxel that is not occupied is unknown, never free, and a planner must not read its
/// absence as "known to be empty".
#include <octomap/OcTree.h>

#include "pipeline/core/sensor_cloud.hpp"
#include "stages/mapping/octomap_insert.hpp"

namespace cellmap {

/// Options of buildEndpointOctree(): OctoMap's sensor model without the miss.
struct EndpointOptions {
  /// Leaf voxel edge, m (> 0).
  double resolution_m = 0.0032;
  /// Points farther than this from their sensor origin are dropped (not marked); m, <= 0: none.
  double max_range_m = -1.0;
  /// Occupancy probability of one hit, in (0.5, 1).
  double prob_hit = 0.7;
  /// Upper clamping bound of a voxel's probability, in (0.5, 1).
  double clamping_max = 0.971;
  /// Probability above which a voxel counts as occupied, in (0, clamping_max); with the
  /// defaults one hit makes a voxel occupied.
  double occupancy_threshold = 0.5;
  /// Collapse nodes whose eight children are equal leaves at the end.
  bool prune = true;

  /// Throws ConfigError naming the member if a value is out of range.
  void validate() const;
};

/// Builds the tree that per-profile insertion would build if it marked only the end voxels: each
/// profile gives every distinct voxel holding one of its points (within max range) one hit, as
/// OcTree::updateNode(key, true) with OctoMap's arithmetic and clamping; no voxel gets a miss.
/// Ends with updateInnerOccupancy() and, when options.prune, prune(). Throws ConfigError for bad
/// options or a cloud beyond the key range, Error for an inconsistent cloud or a non-finite origin.
[[nodiscard]] OctomapResult buildEndpointOctree(const SensorCloud& cloud,
                                                const EndpointOptions& options = {},
                                                const OctomapProgress& progress = {});

}  // namespace cellmap
