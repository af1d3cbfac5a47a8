#include "stages/mapping/tile_tree.hpp"

#include <cmath>
#include <cstring>
#include <utility>

#include "pipeline/core/error.hpp"
#include "stages/mapping/octree_splice.hpp"

namespace cellmap::tiles {

namespace {
constexpr unsigned kLeafDepth = 16;

/// The records of one node and its subtree, read into `node` (already allocated).
void readInto(std::string_view data, std::size_t& pos, octomap::OcTreeNode& node, unsigned depth,
              std::size_t& nodes, const std::string& source) {
  constexpr std::size_t kRecord = sizeof(float) + 1;
  if (data.size() - pos < kRecord)
    throw InputError(source + ": the tile's node records end inside a record (byte " +
                     std::to_string(pos) + " of " + std::to_string(data.size()) + ")");
  float value = 0.0F;
  std::memcpy(&value, data.data() + pos, sizeof(float));
  const auto children = static_cast<unsigned char>(data[pos + sizeof(float)]);
  pos += kRecord;
  if (!std::isfinite(value))
    throw InputError(source + ": a node record at byte " + std::to_string(pos - kRecord) +
                     " holds a non-finite log-odds value");
  node.setValue(value);
  if (children == 0) return;
  if (depth >= kLeafDepth)
    throw InputError(source + ": a node record at byte " + std::to_string(pos - kRecord) +
                     " has children below the leaf depth 16");
  for (unsigned i = 0; i < 8; ++i) {
    if ((children >> i & 1u) == 0) continue;
    octomap::OcTreeNode* child = splice::createChild(node, i);
    ++nodes;
    readInto(data, pos, *child, depth + 1, nodes, source);
  }
}

void appendNode(const octomap::OcTree& model, const octomap::OcTreeNode* node, std::string& out) {
  const float value = node->getValue();
  char record[sizeof(float) + 1];
  std::memcpy(record, &value, sizeof(float));
  unsigned char children = 0;
  for (unsigned i = 0; i < 8; ++i)
    if (model.nodeChildExists(node, i)) children = static_cast<unsigned char>(children | 1u << i);
  record[sizeof(float)] = static_cast<char>(children);
  out.append(record, sizeof record);
  for (unsigned i = 0; i < 8; ++i)
    if ((children >> i & 1u) != 0) appendNode(model, model.getNodeChild(node, i), out);
}
}  // namespace

TileSet::TileSet(TileSet&& other) noexcept : tiles(std::move(other.tiles)) { other.tiles.clear(); }

TileSet& TileSet::operator=(TileSet&& other) noexcept {
  if (this != &other) {
    for (TileTree& t : tiles) splice::deleteSubtree(t.root);
    tiles = std::move(other.tiles);
    other.tiles.clear();
  }
  return *this;
}

TileSet::~TileSet() {
  for (TileTree& t : tiles) splice::deleteSubtree(t.root);
}

void finishSubtree(const octomap::OcTree& model, octomap::OcTreeNode* node, unsigned depth,
                   unsigned stop, bool prune, std::size_t& nodes) {
  if (depth == stop || !model.nodeHasChildren(node)) return;
  for (unsigned i = 0; i < 8; ++i)
    if (model.nodeChildExists(node, i))
      finishSubtree(model, model.getNodeChild(node, i), depth + 1, stop, prune, nodes);
  if (prune && depth > 0 && model.isNodeCollapsible(node)) {
    node->copyData(*model.getNodeChild(node, 0));
    octomap::AbstractOcTreeNode**& children = splice::childrenOf(*node);
    for (unsigned i = 0; i < 8; ++i) delete static_cast<octomap::OcTreeNode*>(children[i]);
    delete[] children;
    children = nullptr;
    nodes -= 8;
  } else {
    node->updateOccupancyChildren();
  }
}

void spliceTiles(TileSet&& set, unsigned depth, bool prune, octomap::OcTree& tree) {
  std::vector<TileTree>& tiles = set.tiles;
  std::size_t present = 0;
  for (const TileTree& t : tiles) present += t.root != nullptr ? 1 : 0;
  if (present == 0) {
    set = TileSet();
    return;
  }
  octomap::OcTreeNode* root = nullptr;
  std::size_t nodes = 0;
  if (depth == 0) {
    for (TileTree& t : tiles)
      if (t.root != nullptr) {
        root = t.root;
        nodes = t.nodes;
        t.root = nullptr;
      }
  } else {
    root = new octomap::OcTreeNode();
    nodes = 1;
    for (TileTree& tile : tiles) {
      if (tile.root == nullptr) continue;
      octomap::OcTreeNode* node = root;
      for (unsigned d = 0; d + 1 < depth; ++d) {
        const unsigned child = static_cast<unsigned>(tile.code >> (3 * (depth - 1 - d))) & 7u;
        if (tree.nodeChildExists(node, child)) {
          node = tree.getNodeChild(node, child);
        } else {
          node = splice::createChild(*node, child);
          ++nodes;
        }
      }
      splice::attachChild(*node, static_cast<unsigned>(tile.code & 7u), tile.root);
      nodes += tile.nodes;
      tile.root = nullptr;  // the tree owns it from here on
    }
    finishSubtree(tree, root, 0, depth, prune, nodes);
  }
  set = TileSet();
  splice::setContent(tree, root, nodes);
}

void appendRecords(const octomap::OcTree& model, const octomap::OcTreeNode* root,
                   std::string& out) {
  if (root != nullptr) appendNode(model, root, out);
}

octomap::OcTreeNode* parseRecords(std::string_view data, std::size_t& pos, unsigned depth,
                                  std::size_t& nodes, const std::string& source) {
  auto* root = new octomap::OcTreeNode();
  nodes = 1;
  try {
    readInto(data, pos, *root, depth, nodes, source);
  } catch (...) {
    splice::deleteSubtree(root);
    nodes = 0;
    throw;
  }
  return root;
}

}  // namespace cellmap::tiles
