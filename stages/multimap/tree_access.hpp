#pragma once
/// Internal to the library: creating a tree's root from outside. OctoMap has no public call for
/// it, so a member pointer formed in a derived class reaches the protected fields of a plain
/// OcTree (the result stays a plain octomap::OcTree, written and read as "OcTree").
#include <octomap/OcTree.h>

#include <memory>

namespace cellmap::multimap::detail {

/// An empty tree with the source's resolution, sensor model, thresholds and clamping.
[[nodiscard]] inline std::unique_ptr<octomap::OcTree> emptyLike(const octomap::OcTree& source) {
  auto tree = std::make_unique<octomap::OcTree>(source.getResolution());
  tree->setProbHit(source.getProbHit());
  tree->setProbMiss(source.getProbMiss());
  tree->setClampingThresMin(source.getClampingThresMin());
  tree->setClampingThresMax(source.getClampingThresMax());
  tree->setOccupancyThres(source.getOccupancyThres());
  return tree;
}

struct RootAccess : octomap::OcTree {
  /// Gives an empty tree its root node; children are then added with createNodeChild().
  static octomap::OcTreeNode* createRoot(octomap::OcTree& tree) {
    auto* node = new octomap::OcTreeNode();
    tree.*(&RootAccess::root) = node;
    tree.*(&RootAccess::tree_size) = 1;
    tree.*(&RootAccess::size_changed) = true;
    return node;
  }
};

}  // namespace cellmap::multimap::detail
