#include "stages/mapping/octree_stats.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <sstream>

namespace cellmap {

OctreeStatsBuilder::OctreeStatsBuilder(const octomap::OcTree& model)
    : model_(model),
      lo_(Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity())),
      hi_(-lo_) {
  s_.resolution_m = model.getResolution();
  s_.tree_depth = model.getTreeDepth();
  s_.per_depth.resize(s_.tree_depth + 1);
  for (unsigned d = 0; d <= s_.tree_depth; ++d) {
    s_.per_depth[d].depth = d;
    s_.per_depth[d].voxel_size_m = model.getNodeSize(d);
  }
}

void OctreeStatsBuilder::addNode(const octomap::OcTreeKey& key, unsigned depth,
                                 const octomap::OcTreeNode& node, bool leaf) {
  DepthStats& d = s_.per_depth[depth];
  ++d.nodes;
  if (!leaf) return;
  ++d.leaves;
  if (model_.isNodeOccupied(node))
    ++d.occupied_leaves;
  else
    ++d.free_leaves;
  const double half = model_.getNodeSize(depth) / 2.0;
  const Eigen::Vector3d center(model_.keyToCoord(key[0], depth), model_.keyToCoord(key[1], depth),
                               model_.keyToCoord(key[2], depth));  // double, not point3d's float
  lo_ = lo_.cwiseMin(center - Eigen::Vector3d::Constant(half));
  hi_ = hi_.cwiseMax(center + Eigen::Vector3d::Constant(half));
}

void OctreeStatsBuilder::addSubtree(const octomap::OcTreeNode& node, const octomap::OcTreeKey& key,
                                    unsigned depth) {
  const bool leaf = !model_.nodeHasChildren(&node);
  addNode(key, depth, node, leaf);
  if (leaf) return;
  for (unsigned i = 0; i < 8; ++i)
    if (model_.nodeChildExists(&node, i))
      addSubtree(*model_.getNodeChild(&node, i), childCenterKey(key, depth, i), depth + 1);
}

OctreeStats OctreeStatsBuilder::finish() {
  OctreeStats s = s_;
  for (const auto& d : s.per_depth) {
    s.nodes += d.nodes;
    s.leaves += d.leaves;
    s.occupied_leaves += d.occupied_leaves;
    s.free_leaves += d.free_leaves;
  }
  s.empty = s.leaves == 0;
  if (!s.empty) {
    s.bbox_min = lo_;
    s.bbox_max = hi_;
  }
  // OcTree::memoryUsage(): the tree object (what an empty tree reports), every node, and each
  // inner node's array of eight child pointers.
  s.memory_bytes = octomap::OcTree(s.resolution_m).memoryUsage() +
                   s.nodes * sizeof(octomap::OcTreeNode) +
                   (s.nodes - s.leaves) * sizeof(octomap::OcTreeNode* [8]);
  return s;
}

octomap::OcTreeKey childCenterKey(const octomap::OcTreeKey& key, unsigned depth, unsigned i) {
  octomap::OcTreeKey child;
  const auto offset = static_cast<octomap::key_type>(32768u >> (depth + 1));
  octomap::computeChildKey(i, offset, key, child);
  return child;
}

OctreeStats octreeStats(const octomap::OcTree& tree) {
  OctreeStatsBuilder builder(tree);
  if (tree.getRoot() != nullptr)
    builder.addSubtree(*tree.getRoot(), octomap::OcTreeKey(32768, 32768, 32768), 0);
  OctreeStats s = builder.finish();
  s.memory_bytes = tree.memoryUsage();
  return s;
}

nlohmann::json toJson(const OctreeStats& s) {
  nlohmann::json per_depth = nlohmann::json::array();
  for (const auto& d : s.per_depth)
    per_depth.push_back({{"depth", d.depth},
                         {"voxel_size_m", d.voxel_size_m},
                         {"nodes", d.nodes},
                         {"leaves", d.leaves},
                         {"occupied_leaves", d.occupied_leaves},
                         {"free_leaves", d.free_leaves}});
  nlohmann::json j = {{"resolution_m", s.resolution_m},
                      {"tree_depth", s.tree_depth},
                      {"nodes", s.nodes},
                      {"leaves", s.leaves},
                      {"occupied_leaves", s.occupied_leaves},
                      {"free_leaves", s.free_leaves},
                      {"empty", s.empty},
                      {"memory_bytes", s.memory_bytes},
                      {"per_depth", per_depth}};
  if (!s.empty)
    j["bbox_m"] = {{"min", {s.bbox_min.x(), s.bbox_min.y(), s.bbox_min.z()}},
                   {"max", {s.bbox_max.x(), s.bbox_max.y(), s.bbox_max.z()}}};
  return j;
}

namespace {

std::string formatSize(double m) {
  char buf[64];
  if (m < 1.0)
    std::snprintf(buf, sizeof buf, "%.1f mm", m * 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.3f m", m);
  return buf;
}

std::string formatBytes(std::size_t bytes) {
  char buf[64];
  if (bytes < 1024)
    std::snprintf(buf, sizeof buf, "%zu B", bytes);
  else if (bytes < 1024 * 1024)
    std::snprintf(buf, sizeof buf, "%.1f KiB", static_cast<double>(bytes) / 1024.0);
  else
    std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return buf;
}

}  // namespace

std::string formatStatsTable(const OctreeStats& s) {
  std::ostringstream out;
  char line[256];
  out << "resolution " << formatSize(s.resolution_m) << ", depth " << s.tree_depth << ", "
      << s.nodes << " nodes, " << s.leaves << " leaves (" << s.occupied_leaves << " occupied, "
      << s.free_leaves << " free), memory " << formatBytes(s.memory_bytes) << "\n";
  if (s.empty) {
    out << "known space: none\n";
  } else {
    std::snprintf(line, sizeof line, "known space: [%.3f, %.3f] x [%.3f, %.3f] x [%.3f, %.3f] m\n",
                  s.bbox_min.x(), s.bbox_max.x(), s.bbox_min.y(), s.bbox_max.y(), s.bbox_min.z(),
                  s.bbox_max.z());
    out << line;
  }
  std::snprintf(line, sizeof line, "%5s  %12s  %10s  %10s  %10s  %10s\n", "depth", "voxel size",
                "nodes", "leaves", "occupied", "free");
  out << line;
  for (const auto& d : s.per_depth) {
    if (d.nodes == 0) continue;
    std::snprintf(line, sizeof line, "%5u  %12s  %10zu  %10zu  %10zu  %10zu\n", d.depth,
                  formatSize(d.voxel_size_m).c_str(), d.nodes, d.leaves, d.occupied_leaves,
                  d.free_leaves);
    out << line;
  }
  std::snprintf(line, sizeof line, "%5s  %12s  %10zu  %10zu  %10zu  %10zu\n", "all", "", s.nodes,
                s.leaves, s.occupied_leaves, s.free_leaves);
  out << line;
  return out.str();
}

}  // namespace cellmap
