#pragma once
/// Subtrees of OcTreeNodes built away from any OcTree, and spliced into one afterwards. OctoMap
/// grows a tree only through its own methods, each of which counts the tree's nodes in one plain
/// size_t: threads cannot grow one tree's disjoint subtrees at once. These helpers allocate and
/// free nodes exactly as OctoMap does (new OcTreeNode, a new[] array of 8 child pointers, deleted
/// by OcTree::clear()), so a spliced subtree is indistinguishable from one OctoMap grew, and set
/// the node count the tree reports (and writes into .bt and .ot headers).
#include <octomap/OcTree.h>

#include <cstddef>

namespace cellmap::splice {

namespace detail {
/// Protected members named through a derived class, as C++ allows for pointers to members; never
/// instantiated.
struct NodeMembers : octomap::OcTreeNode {
  static auto childrenMember() { return &NodeMembers::children; }
};
struct TreeMembers : octomap::OcTree {
  static auto rootMember() { return &TreeMembers::root; }
  static auto sizeMember() { return &TreeMembers::tree_size; }
  static auto sizeChangedMember() { return &TreeMembers::size_changed; }
};
}  // namespace detail

/// The child pointer array of a node (nullptr: no children).
[[nodiscard]] inline octomap::AbstractOcTreeNode**& childrenOf(octomap::OcTreeNode& node) {
  return node.*detail::NodeMembers::childrenMember();
}

/// Puts `child` (owned from then on by `node`'s tree) as child `i` of `node`, where none is;
/// allocates the child array as OcTree::createNodeChild does.
inline void attachChild(octomap::OcTreeNode& node, unsigned i, octomap::OcTreeNode* child) {
  octomap::AbstractOcTreeNode**& children = childrenOf(node);
  if (children == nullptr) {
    children = new octomap::AbstractOcTreeNode*[8];
    for (unsigned c = 0; c < 8; ++c) children[c] = nullptr;
  }
  children[i] = child;
}

/// A new child `i` of `node`, as OcTree::createNodeChild makes it, without touching any tree.
inline octomap::OcTreeNode* createChild(octomap::OcTreeNode& node, unsigned i) {
  auto* child = new octomap::OcTreeNode();
  attachChild(node, i, child);
  return child;
}

/// Frees a subtree as OcTree::clear() does.
inline void deleteSubtree(octomap::OcTreeNode* node) {
  if (node == nullptr) return;
  octomap::AbstractOcTreeNode**& children = childrenOf(*node);
  if (children != nullptr) {
    for (unsigned c = 0; c < 8; ++c) deleteSubtree(static_cast<octomap::OcTreeNode*>(children[c]));
    delete[] children;
    children = nullptr;
  }
  delete node;
}

/// Makes `root` (with its subtree of `nodes` nodes, root included) the tree's content; the tree
/// must be empty.
inline void setContent(octomap::OcTree& tree, octomap::OcTreeNode* root, std::size_t nodes) {
  tree.*detail::TreeMembers::rootMember() = root;
  tree.*detail::TreeMembers::sizeMember() = nodes;
  tree.*detail::TreeMembers::sizeChangedMember() = true;
}

}  // namespace cellmap::splice
