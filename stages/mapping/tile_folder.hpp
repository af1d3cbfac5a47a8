#pragma once
/// Tile folders: a tree's tiles (tile_tree.hpp) on disk, one file per tile, written by one or by
/// several writers (threads of one process, MPI ranks), and everything read from such a folder one
/// tile at a time: the merged map's bytes (`cellmap merge`), its statistics and its Multimap.
///
/// The format (README "Formats", version 1):
///  - `tile-<k>-<code>.ot`, one per tile holding a voxel, `<code>` the tile's code (tile_tree.hpp)
///    in hexadecimal, ⌈3k/4⌉ digits: a valid OctoMap full-format file, so any OctoMap tool opens a
///    tile: the header (`size` = k + the tile's nodes, `res` as OctoMap prints it, a comment line
///    naming the tile), then the chain of the tile's k ancestors from the root, each a record with
///    the tile root's log-odds and the one child on the way down, then the tile's own records
///    (tiles::appendRecords).
///  - `tiles-<w>.yaml`, one manifest part per writer w of `writers`: the format and version, the
///    writer and the number of writers, the tree (resolution in m, the tile depth, whether pruned,
///    the sensor model) and per tile its file, code, node count, byte size, root log-odds, whether
///    the root is a leaf, and its known space (the keys' box of its leaves). A writer writes its
///    tiles first and its part last, each atomically: a part present means its tiles are.
///  - A reader takes every part, requires parts 0..writers−1 to be there and to agree on the tree,
///    refuses a code listed twice, a tile file missing, of another size than listed or with other
///    contents than listed (resolution, depth, code, node count, root), and a tile file listed by
///    no part (a tile of another run).
#include <octomap/OcTree.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "stages/mapping/octree_stats.hpp"
#include "stages/mapping/tile_tree.hpp"

namespace cellmap::tiles {

/// The version of the tile folder format this code writes and reads.
inline constexpr int kTileFolderVersion = 1;

/// What every manifest part says of the tree.
struct FolderTree {
  double resolution_m = 0.0;
  unsigned depth = 0;  ///< the tile depth k, 0..16
  bool pruned = true;  ///< whether the merge prunes the nodes above k (the tiles are finished)
  double prob_hit = 0.7, prob_miss = 0.4, clamping_min = 0.1192, clamping_max = 0.971,
         occupancy_threshold = 0.5;
};

/// One tile as a manifest part lists it.
struct TileEntry {
  std::string file;  ///< the file name inside the folder
  std::uint64_t code = 0;
  std::size_t nodes = 0;     ///< in the tile's subtree, root included
  std::uintmax_t bytes = 0;  ///< the tile file's size
  float root_log_odds = 0.0F;
  bool root_leaf = false;
  /// Its known space: the lower keys (inclusive) and the upper keys (exclusive) of its leaves.
  std::array<std::uint32_t, 6> known{};
  std::string part;  ///< the manifest part that lists it (for messages)
};

/// Writes the tiles of `set` (finished, as spliceTiles takes them; empty tiles are left out) into
/// `dir` as writer `writer` of `writers`: every tile file, then the manifest part, each
/// atomically. `model` gives the resolution and sensor model. Creates `dir`. Throws OutputError
/// naming the file that could not be written.
void writeTileFolder(const octomap::OcTree& model, const TileSet& set, unsigned depth, bool prune,
                     const std::filesystem::path& dir, unsigned writer = 0, unsigned writers = 1);

/// A tile folder opened: its manifest parts read and checked, its tiles' files not yet read.
class TileFolder {
 public:
  /// Reads and checks every manifest part of `dir`. Throws InputError naming the folder or the
  /// part (and its line) for a path that is not a folder, a folder without a part, a missing,
  /// foreign or malformed part, parts that disagree, a code listed twice, a listed tile file
  /// missing or of another size, or a tile file no part lists.
  [[nodiscard]] static TileFolder open(const std::filesystem::path& dir);

  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }
  [[nodiscard]] const FolderTree& tree() const { return tree_; }
  /// In code order (the merged tree's depth-first order).
  [[nodiscard]] const std::vector<TileEntry>& tiles() const { return tiles_; }
  /// The node count of the merged tree (OcTree::size()).
  [[nodiscard]] std::size_t mergedNodes() const { return merged_nodes_; }
  /// A new empty tree with the folder's resolution and sensor model.
  [[nodiscard]] std::unique_ptr<octomap::OcTree> emptyTree() const;

  /// One tile read and checked against its entry: its file's bytes and its subtree.
  struct Loaded {
    std::string bytes;
    std::size_t records_at = 0;  ///< where the tile's own records begin in `bytes`
    TileSet set;                 ///< the one tile
  };
  /// Reads tile i. Throws InputError naming its file for a file that is not what the manifest
  /// says (truncated, corrupt, another resolution, depth or code).
  [[nodiscard]] Loaded load(std::size_t i) const;

  /// The merged tree's nodes above the tile depth, pruned there as the merged tree is, down to
  /// stand-ins for the tiles' roots (their values; a stand-in for a root with children has one
  /// placeholder child, none of the merged tree's); nullptr for an empty folder.
  [[nodiscard]] const octomap::OcTreeNode* upperRoot() const;
  /// The index of the tile of `code`, or -1.
  [[nodiscard]] long tileAt(std::uint64_t code) const;
  /// An empty tree with the folder's resolution and sensor model (the nodes' accessors).
  [[nodiscard]] const octomap::OcTree& model() const { return *model_; }

 private:
  struct Upper;
  std::filesystem::path dir_;
  FolderTree tree_;
  std::vector<TileEntry> tiles_;
  std::size_t merged_nodes_ = 0;
  std::shared_ptr<Upper> upper_;
  std::shared_ptr<octomap::OcTree> model_;
};

/// Writes the merged tree of the folder to `out` (.bt or .ot), atomically: exactly the bytes
/// writeOctree() writes for the tree spliceTiles() makes of the tiles, holding one tile at a
/// time. Throws ConfigError for another extension, InputError for a bad folder or tile.
void mergeTileFolder(const TileFolder& folder, const std::filesystem::path& out);

/// The statistics octreeStats() gives for the merged tree read from a merged file (default
/// sensor model), one tile at a time.
[[nodiscard]] OctreeStats tileFolderStats(const TileFolder& folder);

}  // namespace cellmap::tiles
