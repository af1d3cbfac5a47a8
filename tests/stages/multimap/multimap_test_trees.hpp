#pragma once
/// Small generators and comparisons for the Multimap tests: random OcTrees, random paths, and a
/// node-by-node listing of a tree.
#include <octomap/OcTree.h>

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "pipeline/core/process_path.hpp"

namespace cellmap::multimap::test {

/// A random tree: resolution from a small set, occupied and free voxels scattered in a random
/// region (holes of unknown space between them unless `dense`), some fully filled aligned blocks
/// (so OctoMap prunes them into coarser leaves), some repeated updates (varied log-odds).
/// Inner nodes are up to date.
[[nodiscard]] std::unique_ptr<octomap::OcTree> randomTree(std::mt19937& rng, bool dense);

/// Random waypoints (1–4) in and around the tree's known space.
[[nodiscard]] ProcessPath randomPath(std::mt19937& rng, const octomap::OcTree& tree);

/// Every node of the tree in iterator order: (depth, lower-corner key) code and log-odds.
struct NodeRecord {
  std::uint64_t code;
  float log_odds;
  bool operator==(const NodeRecord& o) const { return code == o.code && log_odds == o.log_odds; }
};
[[nodiscard]] std::vector<NodeRecord> nodesOf(const octomap::OcTree& tree);

/// Empty when equal; else where the first difference is.
[[nodiscard]] std::string firstDifference(const octomap::OcTree& a, const octomap::OcTree& b);

}  // namespace cellmap::multimap::test
