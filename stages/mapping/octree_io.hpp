#pragma once
/// Reading OctoMap files: the one reader every command uses (`stats`, `multimap`, `render`,
/// `check`, the benchmarks). (Writing is in stages/export/octree_writer.hpp.)
///
/// OctoMap's own reader trusts its input: it parses the header as whitespace tokens, recurses
/// over the node records without a depth limit and ignores read failures. So this reader walks
/// the whole file itself first and hands OctoMap only bytes it has walked:
///  - the header, after the first line `# Octomap OcTree binary file` (.bt) or
///    `# Octomap OcTree file` (.ot), is one entry per line: `id NAME`, `size COUNT`, `res METRES`
///    and `data`, each key once, comment lines (`# ...`) and blank lines between. A line that
///    OctoMap's token parse could read differently from this line parse (`res 0.1 data`, `id` with
///    its value on the next line, an unknown key, a value with trailing characters) is refused;
///  - `res` is a plain decimal number within [kMinResolution_m, kMaxResolution_m]; `size` a
///    decimal count below 2^32 (OctoMap's `unsigned`);
///  - the node records are walked iteratively (no recursion), every inner node above the leaf
///    depth 16, `.ot` values finite; their count must equal `size` and the records must end
///    exactly at the end of the file;
///  - only then does OctoMap read the tree, from a stream of exactly those records, into a tree
///    made at the validated resolution (`.ot`: the inner nodes' values are recomputed as the
///    maximum of their children, which the Multimap relies on).
#include <octomap/OcTree.h>

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "pipeline/core/progress_callback.hpp"

namespace cellmap {

/// The resolutions a map file may declare, in metres: 1 µm to 100 m. Outside this range no robot
/// cell map makes sense, and OctoMap's key arithmetic loses its precision.
inline constexpr double kMinResolution_m = 1e-6;
inline constexpr double kMaxResolution_m = 100.0;

/// Reads an OcTree from `.bt` (OctoMap binary: occupancy thresholded to free/occupied) or `.ot`
/// (OctoMap full format: log-odds kept; must hold an OcTree, not e.g. a ColorOcTree). Throws
/// InputError naming the file (and the header line) for a missing file, an extension other than
/// .bt/.ot, a header that breaks the rules above, a tree of another type, or node records that
/// are truncated, corrupt, deeper than 16 levels, differ in number from the header or are
/// followed by other bytes. `progress` counts the bytes of node records OctoMap has read (the check
/// before it takes a small part of the time).
[[nodiscard]] std::unique_ptr<octomap::OcTree> readOctree(const std::filesystem::path& path,
                                                          const ProgressCallback& progress = {});

/// A `.bt` file checked as readOctree() checks it, but not made into a tree: its resolution and
/// node records, for building a Multimap straight from them (multimap::buildFromBinary).
struct BinaryOctree {
  double resolution_m = 0.0;
  std::size_t nodes = 0;  ///< the header's node count
  std::string bytes;      ///< the whole file
  std::size_t data_offset = 0;
  /// The node records, from the root's on (empty for an empty tree).
  [[nodiscard]] std::string_view data() const {
    return std::string_view(bytes).substr(data_offset);
  }
};
[[nodiscard]] BinaryOctree readBinaryOctree(const std::filesystem::path& path);

}  // namespace cellmap
