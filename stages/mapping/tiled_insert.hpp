#pragma once
/// The tiled method of map.octomap (InsertMethod::Tiled): the tree cut at depth k into tiles, the
/// octree nodes at depth k, each grown by its own thread and merged.
///
/// Why the tree is exactly stock's. Every voxel lies in exactly one tile (its key's top k bits of
/// each axis), and the keys come from the one global ray cast of computeScanUpdate(), so a
/// profile's update set restricted to a tile is that tile's share of the global set: no ray is
/// cast again per tile. A tile applies its shares strictly in profile order, so every leaf sees
/// the same sequence of updates, with the same clamping and early exits (which depend on the leaf
/// alone), as under insertPointCloud: the leaves, and the set of known voxels, are identical.
/// OctoMap's inner nodes are a function of the leaves: updateInnerOccupancy() sets each inner node
/// to the maximum of its children, and prune() collapses, bottom-up, every node whose eight
/// children are leaves of equal value (never the root); the result is the unique fully pruned
/// tree, whatever order the nodes are visited in. So finishing every tile's subtree (on threads)
/// and then the nodes above depth k gives OctoMap's inner nodes. Eager evaluation
/// (lazy_eval = false) prunes and updates inner nodes along every update's path; a node it pruned
/// is expanded into eight equal leaves when touched again, so it too ends with the same leaves and
/// with no collapsible node left: the fully pruned tree, which the tiled method builds by pruning
/// at the end (as the parallel method does).
///
/// A tile is a unit of work that needs only the profiles' update sets restricted to it and the
/// sensor model; its finished subtree is spliced under the upper nodes (octree_splice.hpp).
#include <octomap/OcTree.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "pipeline/core/sensor_cloud.hpp"
#include "stages/mapping/octomap_insert.hpp"
#include "stages/mapping/tile_tree.hpp"

namespace cellmap {

/// The box of the cloud's points and of the sensor origins of its profiles with points: where
/// every ray lies (lo > hi for an empty cloud).
void rayBox(const SensorCloud& cloud, const ProfileGroups& groups, Eigen::Vector3d& lo,
            Eigen::Vector3d& hi);

/// The tile depth `tile_depth: -1` picks: tiles small enough that the cloud's bounding box (its
/// points and sensor origins) spans about 16 of them (4 per thread beyond 4 threads) along its
/// longest side, so that the threads share the work evenly; 0 for an empty cloud.
[[nodiscard]] int autoTileDepth(const SensorCloud& cloud, const ProfileGroups& groups,
                                double resolution_m, std::size_t threads);

/// The tiles one insertion grows, when not all of them: an MPI rank's share (rank_insert.hpp).
/// Both tests must be conservative where they filter: a tile kept must see every ray that reaches
/// it, or its leaves would differ from stock's.
class TileSelection {
 public:
  virtual ~TileSelection() = default;
  /// Whether the tile of `code` (tile_tree.hpp's TileTree::code) is grown here.
  [[nodiscard]] virtual bool keep(std::uint64_t code) const = 0;
  /// False only if no kept tile holds a voxel of the ray from `origin` to `end` (its end voxel
  /// included): such a ray is not cast.
  [[nodiscard]] virtual bool mayReach(const octomap::point3d& origin,
                                      const octomap::point3d& end) const = 0;
  /// Called on a worker thread before a kept tile applies a batch's shares (a test's fault hook).
  virtual void onTile(std::uint64_t /*code*/) const {}
};

/// The depth options.tile_depth asks for, autoTileDepth() for -1 with `threads`.
[[nodiscard]] unsigned tileDepth(const SensorCloud& cloud, const ProfileGroups& groups,
                                 const OctomapOptions& options, std::size_t threads);

/// "tile 754 at depth 6 (x 0.1 m to 0.15 m, y ..., z ...)": for messages.
[[nodiscard]] std::string describeTile(const octomap::OcTree& model, std::uint64_t code,
                                       unsigned depth);

/// The tiles at `depth` of the cloud's tree that `selection` keeps (every tile for nullptr), each
/// grown from its share of every profile's updates in profile order and finished (finishSubtree;
/// pruned when options.prune or !options.lazy_eval), not spliced. `model` (empty, with the
/// options' resolution and sensor model) is only read. Fills the stats' counts of points beyond
/// range, tiles and voxel updates (of the kept tiles) and the phases' times. An error while a tile
/// applies its updates names the tile.
[[nodiscard]] tiles::TileSet growTiles(const SensorCloud& cloud, const ProfileGroups& groups,
                                       const OctomapOptions& options, double max_range,
                                       const octomap::OcTree& model, unsigned depth,
                                       const TileSelection* selection, OctomapInsertStats& stats,
                                       const OctomapProgress& progress);

/// Inserts the cloud into `tree` (empty, with the options' resolution and sensor model) by tiles,
/// finishes it (inner nodes; pruned when options.prune or !options.lazy_eval) and fills the stats'
/// counts of points beyond range, tiles and voxel updates and the phases' times. Calls `progress`
/// in profile order.
void insertTiled(const SensorCloud& cloud, const ProfileGroups& groups,
                 const OctomapOptions& options, double max_range, octomap::OcTree& tree,
                 OctomapInsertStats& stats, const OctomapProgress& progress);

/// insertTiled() without the merge: the finished tiles (at depth stats.tile_depth; pruned when
/// options.prune or !options.lazy_eval), for tiles::writeTileFolder() or tiles::spliceTiles().
/// `model` (empty, with the options' resolution and sensor model) is left empty.
[[nodiscard]] tiles::TileSet insertTiledTiles(const SensorCloud& cloud, const ProfileGroups& groups,
                                              const OctomapOptions& options, double max_range,
                                              octomap::OcTree& model, OctomapInsertStats& stats,
                                              const OctomapProgress& progress);

}  // namespace cellmap
