#pragma once
/// Building an OctoMap from a SensorCloud: every profile is one scan, inserted from its own sensor
/// origin, so the rays mark the space between the sensor and the surface free.
#include <octomap/OcTree.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "pipeline/core/sensor_cloud.hpp"

namespace cellmap {

/// How buildOctree() puts the profiles into the tree. Both build exactly the same tree: the same
/// nodes, log-odds and file bytes (tested), for every combination of the other options.
enum class InsertMethod {
  /// One OcTree::insertPointCloud per profile: OctoMap's own code, the baseline.
  Stock,
  /// The profiles' voxel updates (OctoMap's ray keys, deduplicated per profile, occupied winning
  /// over free) computed on `threads` threads, while one thread applies them strictly in profile
  /// order, descending from where the path to the previous voxel branches off.
  Parallel,
  /// The same updates split by tile (the octree nodes at depth tile_depth); every tile applies its
  /// share of each profile in profile order into its own subtree, the tiles spread over `threads`
  /// threads, then the subtrees are merged under the nodes above them (tiled_insert.hpp).
  Tiled,
};

/// The most threads `map.octomap threads` takes.
inline constexpr int kMaxThreads = 1024;

/// The deepest tile depth of the tiled method: tiles of one leaf voxel (OctoMap's tree depth).
inline constexpr int kMaxTileDepth = 16;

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
  /// profile: the same tree, log-odds and file bytes (tested), in about a fifth of the time.
  /// Only the stock method reads it: the parallel and tiled methods always evaluate lazily (and
  /// prune at the end when this is false, as OctoMap's eager updates prune as they go).
  bool lazy_eval = true;
  /// Insert one ray per distinct end voxel of a profile (OctoMap's discretize): faster when many
  /// points of a profile share a voxel, at the cost of counting them as one hit.
  bool discretize = false;
  /// Collapse nodes whose eight children are equal leaves at the end. Without lazy_eval OctoMap
  /// already prunes while inserting, so this only matters together with lazy_eval.
  bool prune = true;
  /// Stock, parallel or tiled insertion (the same tree).
  InsertMethod method = InsertMethod::Parallel;
  /// Threads of the parallel and tiled methods, the applying one included; 0: one per core; at
  /// most kMaxThreads (each holds a window of profiles in memory).
  int threads = 0;
  /// Depth of the tiled method's tiles in [0, 16] (0: one tile, the whole tree; 16: one voxel a
  /// tile); -1: chosen from the cloud's extent and the threads (autoTileDepth()).
  int tile_depth = -1;
  /// Tiled method, when the tree ends pruned (prune or !lazy_eval): between batches, a tile of at
  /// least this many nodes that has doubled since it was last pruned is pruned, as OctoMap's eager
  /// updates prune as they go. The same tree (a pruned node that is updated again is expanded into
  /// eight children of its value, as OctoMap's updateNode does), held at about the size of the
  /// pruned tree instead of every voxel ever touched. 0: any tile that has doubled. Not a config
  /// key (tests set it, with batch_points, to prune often).
  std::size_t tile_prune_nodes = std::size_t{1} << 16;
  /// Tiled method: points a batch holds per thread (0: 32768).
  std::size_t batch_points = 0;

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
  // The tiled method's own counts (0 for the others).
  int tile_depth = 0;                    ///< the tiles' depth
  std::size_t tiles = 0;                 ///< tiles holding a voxel
  std::size_t voxel_updates = 0;         ///< voxel updates applied (each profile's, deduplicated)
  std::size_t growing_prunes = 0;        ///< tiles pruned between batches (tile_prune_nodes)
  std::size_t growing_pruned_nodes = 0;  ///< nodes those prunes freed
  std::size_t rays_skipped = 0;          ///< rays not cast: they reach none of the tiles grown here
  double seconds_rays = 0.0;             ///< wall time of ray casting and deduplication
  double seconds_apply = 0.0;            ///< wall time of splitting by tile and applying
  double seconds_finish = 0.0;           ///< wall time of inner nodes, pruning and the merge
};

/// The map and how it was made.
struct OctomapResult {
  std::unique_ptr<octomap::OcTree> tree;  ///< inner occupancy up to date
  OctomapInsertStats stats;
};

/// Throws ConfigError at `resolution` if the cloud or a sensor origin lies beyond the reach of
/// OctoMap's keys at that resolution (+-resolution * 2^15 around the world origin).
void checkKeyRange(const SensorCloud& cloud, double resolution_m);

/// The points of a cloud grouped by profile: profile p's points are
/// points[order[begin[p]]] ... points[order[begin[p + 1] - 1]], in their order in the cloud.
struct ProfileGroups {
  std::vector<std::size_t> begin;    ///< profiles + 1 offsets into order
  std::vector<std::uint32_t> order;  ///< point indices
  [[nodiscard]] std::size_t count(std::size_t profile) const {
    return begin[profile + 1] - begin[profile];
  }
};
[[nodiscard]] ProfileGroups groupByProfile(const SensorCloud& cloud);

/// Throws Error naming the first profile with points whose sensor origin is not finite.
void checkOrigins(const SensorCloud& cloud, const ProfileGroups& groups);

/// The checks every build runs before it inserts anything (checkConsistent, checkKeyRange,
/// checkOrigins), and the cloud's profile groups.
[[nodiscard]] ProfileGroups checkedGroups(const SensorCloud& cloud, double resolution_m);

/// An empty tree with the options' resolution and sensor model.
[[nodiscard]] std::unique_ptr<octomap::OcTree> emptyTree(const OctomapOptions& options);

/// The end of every build: updateInnerOccupancy(), prune() if asked, the stats' time and rate.
void finishBuild(octomap::OcTree& tree, bool prune, double seconds_so_far,
                 OctomapInsertStats& stats);

/// The points of profile p as OctoMap's floats, into `out`; returns how many lie beyond
/// max_range (> 0) from its origin.
std::size_t gatherProfile(const SensorCloud& cloud, const ProfileGroups& groups, std::size_t p,
                          double max_range, std::vector<octomap::point3d>& out);

/// The stats' counts of profiles inserted and empty, and of points inserted.
void countProfiles(const ProfileGroups& groups, OctomapInsertStats& stats);

/// The threads options.threads asks for (0: one per core).
[[nodiscard]] std::size_t threadCount(const OctomapOptions& options);

/// The stats' seconds and points_per_second.
void setRate(OctomapInsertStats& stats, double seconds);

/// A profile's sensor origin as OctoMap's float point.
[[nodiscard]] octomap::point3d sensorOrigin(const ProfileInfo& profile);

/// Called after each profile with the number done and the total.
using OctomapProgress = std::function<void(std::size_t profiles_done, std::size_t profiles_total)>;

/// Builds the OcTree: the points are grouped by their profile (in profile index order, contiguous
/// or not), and each group is inserted as insertPointCloud(points, profile origin, max range)
/// does, i.e. ray casting from the profile's own sensor origin (options.method says whether by
/// that call or by the parallel method that builds the same tree). Ends with
/// updateInnerOccupancy() and, when options.prune, prune(). Throws ConfigError for bad options,
/// Error for an inconsistent cloud or a non-finite origin (before inserting anything).
[[nodiscard]] OctomapResult buildOctree(const SensorCloud& cloud,
                                        const OctomapOptions& options = {},
                                        const OctomapProgress& progress = {});

}  // namespace cellmap
