#pragma once
/// Writing an OcTree in OctoMap's own formats, readable by every OctoMap tool.
#include <octomap/OcTree.h>

#include <filesystem>

#include "pipeline/core/progress_callback.hpp"

namespace cellmap {

/// Writes the tree to `.bt` (OctoMap binary: each leaf thresholded to free/occupied, the tree
/// written as it is, not pruned first — OctoMap's writeBinaryConst, so the tree is not modified) or
/// `.ot` (full: log-odds kept), atomically (temporary file beside the target, then rename). Throws
/// Error naming the file for an unknown extension (allowed: .bt, .ot) or a failed write; a failed
/// write leaves an existing file at `path` untouched.
/// `progress` counts the bytes written, of an estimate of the file's size.
void writeOctree(const octomap::OcTree& tree, const std::filesystem::path& path,
                 const ProgressCallback& progress = {});

}  // namespace cellmap
