#include "stages/mapping/octree_stats.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <sstream>

namespace cellmap {

OctreeStats octreeStats(const octomap::OcTree& tree) {
  OctreeStats s;
  s.resolution_m = tree.getResolution();
  s.tree_depth = tree.getTreeDepth();
  s.memory_bytes = tree.memoryUsage();
  s.per_depth.resize(s.tree_depth + 1);
  for (unsigned d = 0; d <= s.tree_depth; ++d) {
    s.per_depth[d].depth = d;
    s.per_depth[d].voxel_size_m = tree.getNodeSize(d);
  }
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (auto it = tree.begin_tree(), end = tree.end_tree(); it != end; ++it) {
    DepthStats& d = s.per_depth[it.getDepth()];
    ++d.nodes;
    if (!it.isLeaf()) continue;
    ++d.leaves;
    if (tree.isNodeOccupied(*it))
      ++d.occupied_leaves;
    else
      ++d.free_leaves;
    const double half = it.getSize() / 2.0;
    const octomap::OcTreeKey key = it.getKey();
    const unsigned depth = it.getDepth();
    const Eigen::Vector3d center(tree.keyToCoord(key[0], depth), tree.keyToCoord(key[1], depth),
                                 tree.keyToCoord(key[2], depth));  // double, not point3d's float
    lo = lo.cwiseMin(center - Eigen::Vector3d::Constant(half));
    hi = hi.cwiseMax(center + Eigen::Vector3d::Constant(half));
  }
  for (const auto& d : s.per_depth) {
    s.nodes += d.nodes;
    s.leaves += d.leaves;
    s.occupied_leaves += d.occupied_leaves;
    s.free_leaves += d.free_leaves;
  }
  s.empty = s.leaves == 0;
  if (!s.empty) {
    s.bbox_min = lo;
    s.bbox_max = hi;
  }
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
