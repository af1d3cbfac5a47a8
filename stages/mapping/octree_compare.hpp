#pragma once
/// Whether two OcTrees are the same tree: node by node (structure, key, depth, log-odds) and byte
/// by byte in both OctoMap file formats.
#include <octomap/OcTree.h>

#include <string>

namespace cellmap {

/// The first difference between two trees, in words ("" when identical): resolution or size,
/// then the first node (depth-first, in OctoMap's order) whose key, depth, children or log-odds
/// differ (log-odds compared bit for bit), then the .bt and .ot bytes.
[[nodiscard]] std::string octreeDifference(const octomap::OcTree& a, const octomap::OcTree& b);

}  // namespace cellmap
