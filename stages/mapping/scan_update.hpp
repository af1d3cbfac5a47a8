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

/// A voxel key in 48 bits (x | y << 16 | z << 32); kOccupiedBit marks an occupied update.
using PackedCell = std::uint64_t;
inline constexpr PackedCell kOccupiedBit = PackedCell{1} << 48;
inline constexpr PackedCell kKeyMask = kOccupiedBit - 1;

[[nodiscard]] inline PackedCell packKey(const octomap::OcTreeKey& key) {
  return PackedCell{key[0]} | PackedCell{key[1]} << 16 | PackedCell{key[2]} << 32;
}
[[nodiscard]] inline octomap::OcTreeKey unpackKey(PackedCell cell) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(cell & 0xffff),
                            static_cast<octomap::key_type>((cell >> 16) & 0xffff),
                            static_cast<octomap::key_type>((cell >> 32) & 0xffff));
}

/// A set of packed keys, each with a 32-bit value: open addressing with linear probing, cleared in
/// constant time (a generation number per slot). Several times faster than OctoMap's KeySet (a
/// node-based std::unordered_set) for the ~10^4 keys of one scan.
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
  octomap::KeyRay ray;
  CellIndex index;
  std::vector<octomap::point3d> points;  ///< the scan's points (filled by the caller)
  std::vector<octomap::point3d> discrete;
};

/// The updates of one scan as insertPointCloud(points, origin, max_range, lazy, discretize)
/// computes them (its computeUpdate / computeDiscreteUpdate, without a bounding box): every voxel
/// once, in the order its first ray reaches it, occupied ones flagged with kOccupiedBit. `geometry`
/// is only asked for keys (any tree of the target's resolution; const, so threads may share it).
/// Replaces `cells`.
void computeScanUpdate(const octomap::OcTree& geometry, const std::vector<octomap::point3d>& points,
                       const octomap::point3d& origin, double max_range, bool discretize,
                       ScanScratch& scratch, std::vector<PackedCell>& cells);

/// Applies updates to a tree the way OcTree::updateNode(key, occupied, lazy_eval = true) does,
/// with the same arithmetic, clamping and early exit, but starting each descent where the path to
/// the previous voxel branches off instead of at the root (consecutive voxels of a ray share most
/// of their path). The tree must change only through this updater while it lives, and must not be
/// pruned (lazy evaluation: call updateInnerOccupancy() and prune() at the end).
class TreeUpdater {
 public:
  explicit TreeUpdater(octomap::OcTree& tree);
  /// One update per cell, hit or miss by its kOccupiedBit.
  void apply(const std::vector<PackedCell>& cells);
  /// `hits` occupied updates of one voxel, as `hits` updateNode(key, true) calls in a row.
  void applyHits(PackedCell cell, std::uint32_t hits);

 private:
  /// The leaf of `key`, created with its path if absent; `existed` tells whether it was there.
  octomap::OcTreeNode* leaf(const octomap::OcTreeKey& key, bool& existed);
  /// `times` updateNode(key, occupied, true) calls in a row (times >= 1).
  void update(const octomap::OcTreeKey& key, bool occupied, std::uint32_t times);

  octomap::OcTree& tree_;
  static constexpr unsigned kDepth = 16;
  octomap::OcTreeNode* path_[kDepth + 1] = {};  ///< the nodes from the root to the last leaf
  octomap::OcTreeKey last_;
  bool have_path_ = false;
  float hit_, miss_, clamp_min_, clamp_max_;
};

}  // namespace cellmap
