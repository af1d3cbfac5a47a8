#pragma once
/// What an OcTree holds: nodes and leaves per depth (the paper's Table 1), occupied and free
/// leaves, the bounding box of known space, memory.
#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace cellmap {

/// Counts at one depth of the tree.
struct DepthStats {
  unsigned depth = 0;         ///< 0 = root
  double voxel_size_m = 0.0;  ///< edge of a node at this depth: resolution * 2^(tree_depth - depth)
  std::size_t nodes = 0;      ///< nodes at this depth (inner and leaves)
  std::size_t leaves = 0;     ///< nodes without children
  std::size_t occupied_leaves = 0;  ///< leaves above the occupancy threshold
  std::size_t free_leaves = 0;      ///< the other leaves
};

/// Statistics of one OcTree.
struct OctreeStats {
  double resolution_m = 0.0;  ///< leaf size at the deepest level
  unsigned tree_depth = 0;    ///< 16 for OctoMap
  std::size_t nodes = 0;      ///< all nodes (= OcTree::size())
  std::size_t leaves = 0;     ///< all leaves
  std::size_t occupied_leaves = 0;
  std::size_t free_leaves = 0;
  bool empty = true;  ///< no known space; the bounding box is then zero
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero();  ///< lower corner of known space, m
  Eigen::Vector3d bbox_max = Eigen::Vector3d::Zero();  ///< upper corner of known space, m
  std::size_t memory_bytes = 0;                        ///< OcTree::memoryUsage()
  std::vector<DepthStats> per_depth;  ///< depths 0..tree_depth, all of them (zeros included)
};

/// One pass over every node of the tree.
[[nodiscard]] OctreeStats octreeStats(const octomap::OcTree& tree);

/// octreeStats() in pieces, for a tree that is never whole in memory (a tile folder): subtrees
/// added where they sit in the tree, each node once.
class OctreeStatsBuilder {
 public:
  /// `model`: the resolution and occupancy threshold.
  explicit OctreeStatsBuilder(const octomap::OcTree& model);
  /// Counts the node at `depth` whose centre key (as OctoMap's iterators give it) is `key`.
  void addNode(const octomap::OcTreeKey& key, unsigned depth, const octomap::OcTreeNode& node,
               bool leaf);
  /// Counts the node and its subtree.
  void addSubtree(const octomap::OcTreeNode& node, const octomap::OcTreeKey& key, unsigned depth);
  /// The totals, the known box and what OcTree::memoryUsage() says of such a tree.
  [[nodiscard]] OctreeStats finish();

 private:
  const octomap::OcTree& model_;
  OctreeStats s_;
  Eigen::Vector3d lo_, hi_;
};

/// The centre key of child i of the node at `depth` with centre key `key`, as OctoMap's
/// iterators compute it.
[[nodiscard]] octomap::OcTreeKey childCenterKey(const octomap::OcTreeKey& key, unsigned depth,
                                                unsigned i);

/// The statistics as JSON (sizes in m, memory in bytes, per_depth as a list).
[[nodiscard]] nlohmann::json toJson(const OctreeStats& stats);

/// A readable text table: a summary, then one row per depth with voxel size, nodes, leaves,
/// occupied and free leaves (depths without nodes are left out).
[[nodiscard]] std::string formatStatsTable(const OctreeStats& stats);

}  // namespace cellmap
