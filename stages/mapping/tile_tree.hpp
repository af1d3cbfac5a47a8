#pragma once
/// Tiles of an OcTree as values: the subtree under one node at the tile depth k, detached from any
/// tree, and the two things done with such subtrees wherever they were grown (on a thread, on an
/// MPI rank, read from a tile file):
///   - finishing them (OctoMap's updateInnerOccupancy() and prune() on the subtree) and splicing
///     them under fresh nodes above depth k into a tree, which is then the tree OctoMap would have
///     built (tiled_insert.hpp says why);
///   - writing a subtree as OctoMap's full-format (.ot) node records and reading such records
///     back, checked, so that a tile can cross a process boundary or sit in a file.
#include <octomap/OcTree.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace cellmap::tiles {

/// One tile: the node at `depth` whose voxels' Morton codes (scan_update.hpp's PackedCell >> 1)
/// begin with the 3·depth bits `code`; the child index at level d (0 at the root) on the way down
/// to it is (code >> 3·(depth − 1 − d)) & 7, OctoMap's computeChildIdx order.
struct TileTree {
  std::uint64_t code = 0;
  octomap::OcTreeNode* root = nullptr;  ///< owned until spliced; nullptr: an empty tile
  std::size_t nodes = 0;                ///< in the subtree, root included
};

/// Tiles that own their subtrees: whatever is not spliced is freed with the set.
class TileSet {
 public:
  TileSet() = default;
  TileSet(const TileSet&) = delete;
  TileSet& operator=(const TileSet&) = delete;
  TileSet(TileSet&& other) noexcept;
  TileSet& operator=(TileSet&& other) noexcept;
  ~TileSet();
  std::vector<TileTree> tiles;
};

/// OctoMap's updateInnerOccupancy() and, when `prune`, prune() on the subtree of `node` at
/// `depth`, not descending to nodes at `stop` or below (finished already): bottom-up, a node whose
/// eight children are leaves of one value takes that value and loses them (OctoMap's pruneNode;
/// never the tree's root, depth 0), any other inner node takes its children's maximum. Subtracts
/// the nodes deleted from `nodes`.
void finishSubtree(const octomap::OcTree& model, octomap::OcTreeNode* node, unsigned depth,
                   unsigned stop, bool prune, std::size_t& nodes);

/// Makes `tree` (empty, of the tiles' resolution) the tree of `set`'s tiles at `depth`, each
/// finished already (finishSubtree down to the leaves): creates the nodes above depth k, finishes
/// them, hands every subtree to the tree (the set is left empty) and sets the tree's node count.
/// Tiles may come in any order, each code at most once; empty tiles are skipped.
void spliceTiles(TileSet&& set, unsigned depth, bool prune, octomap::OcTree& tree);

/// Appends the subtree's OctoMap full-format (.ot) node records, depth first: per node its float
/// log-odds and one byte with bit i set iff child i exists — the bytes OcTree::write() writes for
/// that subtree. Nothing for nullptr.
void appendRecords(const octomap::OcTree& model, const octomap::OcTreeNode* root, std::string& out);

/// Reads one subtree's records (as appendRecords writes them) from `data` at `pos`, advancing
/// `pos` past them: the root at `depth`, no inner node at depth 16, every value finite. Nodes are
/// allocated as OctoMap allocates them (octree_splice.hpp); their count goes into `nodes`. Throws
/// InputError naming `source` for records that end early, go deeper than 16 levels or hold a
/// non-finite value (and frees what it read).
[[nodiscard]] octomap::OcTreeNode* parseRecords(std::string_view data, std::size_t& pos,
                                                unsigned depth, std::size_t& nodes,
                                                const std::string& source);

}  // namespace cellmap::tiles
