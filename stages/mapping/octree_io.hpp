#pragma once
/// Reading OctoMap files. (Writing is in stages/export/octree_writer.hpp.)
#include <octomap/OcTree.h>

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace cellmap {

/// Reads an OcTree from `.bt` (OctoMap binary: occupancy thresholded to free/occupied) or `.ot`
/// (OctoMap full format: log-odds kept; must hold an OcTree, not e.g. a ColorOcTree). Throws
/// InputError naming the file for a missing file, an extension other than .bt/.ot, a file that is
/// not an OctoMap of that format, a tree of another type, or a truncated file (node count differs
/// from the header).
[[nodiscard]] std::unique_ptr<octomap::OcTree> readOctree(const std::filesystem::path& path);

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
