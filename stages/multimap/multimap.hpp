#pragma once
/// The Multimap (the paper's sections 3.2–3.3, made exact in DESIGN.md "The Multimap"): a copy of
/// an OcTree that keeps fine nodes only in resolution areas around a process path and cuts the
/// tree coarser elsewhere, each cut leaf carrying the maximum log-odds of what it replaces.
#include <octomap/OcTree.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/core/process_path.hpp"
#include "pipeline/core/progress_callback.hpp"
#include "stages/multimap/area.hpp"
#include "stages/multimap/depth_plan.hpp"
#include "stages/multimap/multimap_config.hpp"
#include "stages/multimap/multimap_stats.hpp"

namespace cellmap::multimap {

/// The result of one request.
struct Multimap {
  /// A plain OcTree with the source's resolution, sensor model and thresholds; not pruned (and it
  /// must not be: pruning would merge kept nodes). Inner nodes hold the maximum of their children,
  /// as OctoMap expects. Write `.bt` with writeBinaryConst() — writeBinary() prunes first.
  std::unique_ptr<octomap::OcTree> tree;
  DepthPlan plan;
  std::vector<Area> areas;  ///< the areas it was built for (for checkGuarantees())
  MultimapStats stats;      ///< Multimap columns and build time; addSourceStats() adds the source
  std::vector<std::string> warnings;  ///< e.g. a clamped min_voxel; for the caller to show
};

/// The areas of a path: one capsule per segment and radius (one sphere per radius for a
/// single-waypoint path), area i of radius i at depth plan.area_depths[i].
[[nodiscard]] std::vector<Area> pathAreas(const ProcessPath& path,
                                          const std::vector<double>& radii_m,
                                          const DepthPlan& plan);

/// The bounding box of the tree's known space (union of its leaves' cubes, as OctoMap's
/// getMetricMin/Max), found by a branch-and-bound descent instead of a full leaf pass. With a
/// tolerance > 0 the descent skips subtrees that could move a face by at most that much: the box
/// returned is then inside the exact one, and grown by the tolerance it contains it. Empty box for
/// an empty tree.
[[nodiscard]] AlignedBox knownBoundingBox(const octomap::OcTree& tree, double tolerance_m = 0.0);

/// One planning request: validates config and path (ConfigError naming "path" for an empty path,
/// NaN coordinates, or a path entirely outside the map's known bounding box unless
/// allow_path_outside_map), plans depths, builds. The path's positions are taken in the map's
/// frame (world). `progress` counts the nodes visited ("Multimap nodes", their number unknown).
[[nodiscard]] Multimap build(const octomap::OcTree& source, const ProcessPath& path,
                             const MultimapConfig& config, const ProgressCallback& progress = {});

/// The same request built straight from an OctoMap binary file's node records (`data`: from the
/// root's record on, validated, e.g. by readBinaryOctree(); `resolution_m` from its header),
/// without the full tree in memory: node for node and value for value the Multimap that
/// build(the tree OctoMap reads from that file, path, config) gives — the file's leaves are
/// occupied or free at the clamping thresholds, its inner nodes the maximum below. Reads the
/// records once (twice when the path lies outside the map and allow_path_outside_map is set);
/// empty `data` is an empty map. Throws ConfigError as build() does, InputError on records that
/// end early.
[[nodiscard]] Multimap buildFromBinary(std::string_view data, double resolution_m,
                                       const ProcessPath& path, const MultimapConfig& config);

/// A source tree held in pieces (a tile folder, stages/mapping/tile_folder.hpp): the nodes down to
/// `tile_depth` in memory, where every node at that depth with children stands for a subtree
/// (its children there are placeholders) that `load` gives when the builder reaches it — one at
/// a time, released after — and the exact box of the tree's known space.
struct TiledSource {
  const octomap::OcTree* model = nullptr;      ///< resolution, sensor model; accessors of nodes
  const octomap::OcTreeNode* upper = nullptr;  ///< the root; nullptr: an empty tree
  int tile_depth = 0;
  /// The subtree of the node at `tile_depth` whose path from the root is `code` (tile_tree.hpp).
  std::function<std::shared_ptr<const octomap::OcTreeNode>(std::uint64_t code)> load;
  AlignedBox known;
};

/// build(the whole tree, path, config) on a tree in pieces: the same Multimap node for node,
/// holding one piece at a time.
[[nodiscard]] Multimap build(const TiledSource& source, const ProcessPath& path,
                             const MultimapConfig& config, const ProgressCallback& progress = {});

/// The builder itself, for any list of areas. The root is kept; a kept node at depth d with
/// children in the source is expanded iff d < d_out or an area of depth > d accepts it; a kept,
/// unexpanded node is a leaf carrying its source value.
///
/// Cost: visits only the kept nodes (plus their children's existence bits), testing at each only
/// the areas whose bounding box overlaps it and that ask for more depth. Values of cut leaves are
/// the source's inner values, which OctoMap keeps at the maximum of the children (after
/// updateInnerOccupancy(), after reading a file, and after any non-lazy update). Each cut leaf's
/// value is checked against its children; where it differs (stale inner nodes), the maximum over
/// that subtree's leaves is computed by a scan and counted in stats.stale_subtrees (staleness
/// deeper than one level below the cut cannot be seen cheaply: call updateInnerOccupancy() after
/// lazy updates). With UnknownPolicy::Occupied each cut leaf's subtree is scanned for a hole,
/// stopping at the first one: a cut leaf over fully known space costs its whole subtree.
[[nodiscard]] Multimap build(const octomap::OcTree& source, const std::vector<Area>& areas,
                             int d_out, AreaTest test = AreaTest::Intersects,
                             UnknownPolicy unknown = UnknownPolicy::Keep,
                             const ProgressCallback& progress = {});

/// The log-odds `unknown: occupied` gives a cut leaf over unknown space: max(value, the tree's
/// clamping maximum), and at least the occupancy threshold, so it is occupied for every query.
[[nodiscard]] float occupiedLogOdds(const octomap::OcTree& tree, float value);

/// Whether the node's cube is fully covered by known leaves of its subtree (stops at the first
/// hole).
[[nodiscard]] bool fullyKnown(const octomap::OcTree& tree, const octomap::OcTreeNode* node);

/// Maximum log-odds over the leaves of the node's subtree (a full scan).
[[nodiscard]] float subtreeMaxLogOdds(const octomap::OcTree& tree, const octomap::OcTreeNode* node);

}  // namespace cellmap::multimap
