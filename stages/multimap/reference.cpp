#include "stages/multimap/reference.hpp"

#include <algorithm>
#include <limits>
#include <unordered_map>

#include "stages/multimap/multimap.hpp"
#include "stages/multimap/octree_node.hpp"
#include "stages/multimap/tree_access.hpp"

namespace cellmap::multimap {

namespace {

using octomap::OcTree;
using octomap::OcTreeNode;

// The parent of a node.
NodeId parentOf(const NodeId& id) { return nodeIdFromCenterKey(id.key, id.depth - 1); }

// Algorithm 2: addToTree(octoMapNode, multiMapNode). Returns the node's value in the Multimap.
float addToTree(const OcTree& source, const OcTreeNode* s, OcTree& out, OcTreeNode* m,
                const NodeId& id, const std::unordered_map<std::uint64_t, bool>& marks,
                UnknownPolicy unknown) {
  const bool marked = marks.at(id.code());
  if (!source.nodeHasChildren(s)) {
    m->setLogOdds(s->getLogOdds());
  } else if (!marked) {
    float v = subtreeMaxLogOdds(source, s);
    if (unknown == UnknownPolicy::Occupied && !fullyKnown(source, s))
      v = occupiedLogOdds(source, v);
    m->setLogOdds(v);
  } else {
    float v = -std::numeric_limits<float>::infinity();
    for (unsigned i = 0; i < 8; ++i) {
      if (!source.nodeChildExists(s, i)) continue;
      OcTreeNode* mc = out.createNodeChild(m, i);
      v = std::max(
          v, addToTree(source, source.getNodeChild(s, i), out, mc, id.child(i), marks, unknown));
    }
    m->setLogOdds(v);
  }
  return m->getLogOdds();
}

}  // namespace

std::unique_ptr<OcTree> buildReference(const OcTree& source, const std::vector<Area>& areas,
                                       int d_out, AreaTest test, UnknownPolicy unknown) {
  auto out = detail::emptyLike(source);
  if (!source.getRoot()) return out;
  const double res = source.getResolution();

  // Algorithm 1: every node of the source in turn (parents before children); a node is in the
  // Multimap if it is the root or its parent is marked; a node in the Multimap is marked (its
  // children are added) iff it is shallower than d_out or an area asking for more depth accepts it.
  std::unordered_map<std::uint64_t, bool> marks;
  for (auto it = source.begin_tree(), end = source.end_tree(); it != end; ++it) {
    const int depth = static_cast<int>(it.getDepth());
    const NodeId id = nodeIdFromCenterKey(it.getKey(), depth);
    if (depth > 0) {
      const auto parent = marks.find(parentOf(id).code());
      if (parent == marks.end() || !parent->second) continue;  // not in the Multimap
    }
    const NodeBox box = nodeBox(id, res);
    bool mark = depth < d_out;
    for (const auto& a : areas) {
      if (a.depth > depth && accepts(a, test, box.min, box.max)) mark = true;
    }
    marks.emplace(id.code(), mark);
  }

  // Algorithm 2 from the root.
  OcTreeNode* root = detail::RootAccess::createRoot(*out);
  addToTree(source, source.getRoot(), *out, root, NodeId{}, marks, unknown);
  return out;
}

}  // namespace cellmap::multimap
