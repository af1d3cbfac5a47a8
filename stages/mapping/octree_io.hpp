#pragma once
/// Reading OctoMap files. (Writing is in stages/export/octree_writer.hpp.)
#include <octomap/OcTree.h>

#include <filesystem>
#include <memory>

namespace cellmap {

/// Reads an OcTree from `.bt` (OctoMap binary: occupancy thresholded to free/occupied) or `.ot`
/// (OctoMap full format: log-odds kept; must hold an OcTree, not e.g. a ColorOcTree). Throws
/// InputError naming the file for a missing file, an extension other than .bt/.ot, a file that is
/// not an OctoMap of that format, a tree of another type, or a truncated file (node count differs
/// from the header).
[[nodiscard]] std::unique_ptr<octomap::OcTree> readOctree(const std::filesystem::path& path);

}  // namespace cellmap
