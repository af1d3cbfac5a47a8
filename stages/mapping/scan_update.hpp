#pragma once
/// OctoMap's OccupancyOcTreeBase::insertPointCloud taken apart into its two halves, so that the
/// first can run on many threads and the second on one, in scan order:
///   computeScanUpdate()  which voxels one scan changes, and how (free or occupied), and
///   TreeUpdater          applying those changes to the tree.
/// Per scan, insertPointCloud updates every voxel once: the voxels its rays pass (their end voxel
/// excluded) as free, the end voxels as occupied, occupied winning where a voxel is both. The order
/// of the updates within a scan does not change any voxel's value (each is updated once), only the
/// order of the scans does; so applying the scans' updates in scan order builds exactly the tree
/// that per-scan insertPointCloud builds (tested node by node and byte by byte).
#include <octomap/OcTree.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cellmap {

/// A voxel update: the voxel's key as a 48-bit Morton code (x, y, z bits interleaved, x lowest)
/// shifted up by one, and in bit 0 whether the update is a hit. Sorting cells sorts them in the
/// tree's depth-first order: neighbours in the list share the longest paths from the root.
using PackedCell = std::uint64_t;
inline constexpr PackedCell kOccupiedBit = 1;

namespace detail {
/// The 16 bits of v spread to every third bit.
[[nodiscard]] inline std::uint64_t spreadBits(std::uint64_t v) {
  v &= 0xffff;
  v = (v | v << 16) & 0x0000ff0000ffull;
  v = (v | v << 8) & 0x00f00f00f00full;
  v = (v | v << 4) & 0x0c30c30c30c3ull;
  v = (v | v << 2) & 0x249249249249ull;
  return v;
}
/// The inverse of spreadBits.
[[nodiscard]] inline std::uint64_t gatherBits(std::uint64_t v) {
  v &= 0x249249249249ull;
  v = (v | v >> 2) & 0x0c30c30c30c3ull;
  v = (v | v >> 4) & 0x00f00f00f00full;
  v = (v | v >> 8) & 0x0000ff0000ffull;
  v = (v | v >> 16) & 0xffff;
  return v;
}
}  // namespace detail

[[nodiscard]] inline PackedCell packKey(const octomap::OcTreeKey& key) {
  return (detail::spreadBits(key[0]) | detail::spreadBits(key[1]) << 1 |
          detail::spreadBits(key[2]) << 2)
         << 1;
}
[[nodiscard]] inline octomap::OcTreeKey unpackKey(PackedCell cell) {
  const std::uint64_t m = cell >> 1;
  return octomap::OcTreeKey(static_cast<octomap::key_type>(detail::gatherBits(m)),
                            static_cast<octomap::key_type>(detail::gatherBits(m >> 1)),
                            static_cast<octomap::key_type>(detail::gatherBits(m >> 2)));
}

/// A set of packed keys, each with a 32-bit value: open addressing with linear probing, cleared in
/// constant time (a generation number per slot); no allocation per key, unlike OctoMap's KeySet
/// (a node-based std::unordered_set).
class CellIndex {
 public:
  CellIndex();
  /// Forgets every key; keeps the memory.
  void clear();
  /// The value slot of `key`, inserting it with `value` if absent; `inserted` tells which.
  std::uint32_t& insert(PackedCell key, std::uint32_t value, bool& inserted);
  [[nodiscard]] std::size_t size() const { return size_; }

 private:
  struct Slot {
    PackedCell key = 0;
    std::uint32_t value = 0;
    std::uint32_t generation = 0;  ///< the slot is used iff it holds the current generation
  };
  void grow();
  std::vector<Slot> slots_;  ///< a power of two of them, at most half used
  std::uint32_t current_ = 1;
  std::size_t size_ = 0;
  unsigned shift_ = 0;  ///< 64 - log2(capacity)
};

/// What one worker thread reuses from scan to scan.
struct ScanScratch {
  /// 2^15 slots (256 kB, within a core's L2 cache): measured on one thread, 1.5 M points of the
  /// simulated recording, the rays and their deduplication took 1.80 s with 2^12 slots, 1.53 s
  /// with 2^13, 1.29 s with 2^15 and no less with 2^16 (fewer repeats left to sort).
  static constexpr unsigned kRecentBits = 15;
  std::vector<octomap::point3d> points;  ///< the scan's points (filled by the caller)
  CellIndex index;                       ///< discretize: the distinct end voxels
  std::vector<octomap::point3d> discrete;
  std::vector<PackedCell> cast;    ///< every ray's updates before deduplication
  std::vector<PackedCell> sorted;  ///< the radix sort's second buffer
  /// A direct-mapped cache of the recently listed free updates, 2^kRecentBits of them.
  std::vector<std::uint64_t> recent = std::vector<std::uint64_t>(std::size_t{1} << kRecentBits);
};

/// The updates of one scan as insertPointCloud(points, origin, max_range, lazy, discretize)
/// computes them (its computeUpdate / computeDiscreteUpdate, without a bounding box): every voxel
/// once, occupied ones flagged with kOccupiedBit, sorted (depth-first order). `geometry` is only
/// asked for keys (any tree of the target's resolution; const, so threads may share it): OctoMap's
/// coordToKeyChecked and a walk that repeats its computeRayKeys step for step (without storing the
/// ray), so the keys are OctoMap's (tested against computeUpdate). Replaces `cells`.
void computeScanUpdate(const octomap::OcTree& geometry, const std::vector<octomap::point3d>& points,
                       const octomap::point3d& origin, double max_range, bool discretize,
                       ScanScratch& scratch, std::vector<PackedCell>& cells);

/// Applies updates to a tree the way OcTree::updateNode(key, occupied, lazy_eval = true) does,
/// with the same arithmetic, clamping and early exit, but starting each descent where the path to
/// the previous voxel branches off instead of at the root (consecutive voxels of a ray share most
/// of their path). The tree must change only through this updater while it lives (lazy
/// evaluation: call updateInnerOccupancy() and prune() at the end). A pruned node met on the way
/// down (pruned before this updater was made) is expanded as OctoMap's updateNode expands it.
class TreeUpdater {
 public:
  explicit TreeUpdater(octomap::OcTree& tree);
  /// Updates into a subtree that belongs to no tree: `root` is the node at `root_depth` whose cube
  /// holds every cell applied (nullptr: created by the first update), its nodes allocated as
  /// OctoMap does (octree_splice.hpp) and counted in `nodes`. `model` is only read (its sensor
  /// model), so threads growing disjoint subtrees may share it.
  TreeUpdater(const octomap::OcTree& model, octomap::OcTreeNode*& root, unsigned root_depth,
              std::size_t& nodes);
  /// One update per cell, hit or miss by its kOccupiedBit; fastest in sorted order.
  void apply(const PackedCell* begin, const PackedCell* end);
  void apply(const std::vector<PackedCell>& cells) {
    apply(cells.data(), cells.data() + cells.size());
  }
  /// `hits` occupied updates of one voxel, as `hits` updateNode(key, true) calls in a row.
  void applyHits(PackedCell cell, std::uint32_t hits);

 private:
  /// The leaf of `cell`, created with its path if absent; `existed` tells whether it was there.
  octomap::OcTreeNode* leaf(PackedCell cell, bool& existed);
  /// `times` updateNode(key, occupied, true) calls in a row (times >= 1).
  void update(PackedCell cell, std::uint32_t times);
  octomap::OcTreeNode* createChild(octomap::OcTreeNode* node, unsigned child);
  /// OctoMap's expandNode: eight children, each with the node's value.
  void expand(octomap::OcTreeNode* node);

  octomap::OcTree* tree_ = nullptr;  ///< the tree grown; nullptr: a subtree of no tree
  const octomap::OcTree& model_;
  octomap::OcTreeNode** subtree_root_ = nullptr;
  std::size_t* subtree_nodes_ = nullptr;
  unsigned root_depth_ = 0;
  static constexpr unsigned kDepth = 16;
  octomap::OcTreeNode* path_[kDepth + 1] = {};  ///< the nodes from the root to the last leaf
  PackedCell last_ = 0;
  bool have_path_ = false;
  float hit_, miss_, clamp_min_, clamp_max_;
};

}  // namespace cellmap
