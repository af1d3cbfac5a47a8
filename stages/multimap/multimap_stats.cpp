#include "stages/multimap/multimap_stats.hpp"

#include <cstdio>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "stages/multimap/depth_plan.hpp"

namespace cellmap::multimap {

namespace {

using octomap::OcTree;
using octomap::OcTreeNode;

void countDepths(const OcTree& tree, const OcTreeNode* node, std::size_t depth,
                 std::vector<MultimapDepthRow>& rows, bool source, ProgressTicker& ticker) {
  ticker.tick();
  auto& row = rows[depth];
  const bool leaf = !tree.nodeHasChildren(node);
  (source ? row.source_nodes : row.multimap_nodes) += 1;
  if (leaf) {
    (source ? row.source_leaves : row.multimap_leaves) += 1;
    return;
  }
  for (unsigned i = 0; i < 8; ++i) {
    if (tree.nodeChildExists(node, i))
      countDepths(tree, tree.getNodeChild(node, i), depth + 1, rows, source, ticker);
  }
}

}  // namespace

namespace {

// The rows of every depth, empty.
void initRows(MultimapStats& stats, double resolution_m) {
  stats.resolution_m = resolution_m;
  stats.per_depth.assign(kTreeDepth + 1, MultimapDepthRow{});
  for (int d = 0; d <= kTreeDepth; ++d) {
    auto& row = stats.per_depth[static_cast<std::size_t>(d)];
    row.depth = d;
    row.voxel_size_m = voxelSizeAtDepth(resolution_m, d);
  }
}

// The totals and reductions from the rows, and the memory.
void finishRows(MultimapStats& stats, std::size_t source_memory, std::size_t multimap_memory) {
  stats.source_nodes = stats.multimap_nodes = stats.source_leaves = stats.multimap_leaves = 0;
  for (auto& row : stats.per_depth) {
    stats.source_nodes += row.source_nodes;
    stats.multimap_nodes += row.multimap_nodes;
    stats.source_leaves += row.source_leaves;
    stats.multimap_leaves += row.multimap_leaves;
    row.reduction_percent = row.source_nodes == 0
                                ? 0.0
                                : 100.0 * (1.0 - static_cast<double>(row.multimap_nodes) /
                                                     static_cast<double>(row.source_nodes));
  }
  stats.source_memory_bytes = source_memory;
  stats.multimap_memory_bytes = multimap_memory;
  stats.has_source = true;
}

// The nodes per depth of an OctoMap binary file's records, from the one at `at` (depth `depth`)
// on: each record is two bytes, two bits per child (00 none, 01 occupied leaf, 10 free leaf, 11
// a node with children, whose own record follows, depth first). Returns the offset after the
// subtree. The records were validated when read (readBinaryOctree), so a short one is a bug.
std::size_t countRecordDepths(std::string_view data, std::size_t at, std::size_t depth,
                              std::vector<MultimapDepthRow>& rows, std::size_t& inner,
                              ProgressTicker& ticker) {
  if (at + 2 > data.size() || depth >= rows.size())
    throw Error("the map's node records end early (after " + std::to_string(at) + " bytes)");
  ticker.tick();
  const unsigned bits = static_cast<unsigned char>(data[at]) |
                        (static_cast<unsigned>(static_cast<unsigned char>(data[at + 1])) << 8);
  at += 2;
  auto& row = rows[depth];
  ++row.source_nodes;
  if (bits == 0) {
    ++row.source_leaves;
    return at;
  }
  ++inner;
  for (unsigned i = 0; i < 8; ++i) {
    const unsigned child = (bits >> (2 * i)) & 3u;
    if (child == 0) continue;
    if (child == 3) {
      at = countRecordDepths(data, at, depth + 1, rows, inner, ticker);
    } else {
      ++rows[depth + 1].source_nodes;
      ++rows[depth + 1].source_leaves;
    }
  }
  return at;
}

}  // namespace

void addSourceStats(MultimapStats& stats, const OcTree& source, const OcTree& multimap,
                    const ProgressCallback& progress) {
  initRows(stats, source.getResolution());
  ProgressTicker ticker(progress, source.size() + multimap.size(), "nodes", 65536);
  if (source.getRoot()) countDepths(source, source.getRoot(), 0, stats.per_depth, true, ticker);
  if (multimap.getRoot())
    countDepths(multimap, multimap.getRoot(), 0, stats.per_depth, false, ticker);
  finishRows(stats, source.memoryUsage(), multimap.memoryUsage());
}

void addSourceStatsFromBinary(MultimapStats& stats, std::string_view data, double resolution_m,
                              std::size_t source_nodes, const OcTree& multimap,
                              const ProgressCallback& progress) {
  initRows(stats, resolution_m);
  ProgressTicker ticker(progress, source_nodes + multimap.size(), "nodes", 65536);
  std::size_t inner = 0;
  if (!data.empty()) (void)countRecordDepths(data, 0, 0, stats.per_depth, inner, ticker);
  if (multimap.getRoot())
    countDepths(multimap, multimap.getRoot(), 0, stats.per_depth, false, ticker);
  std::size_t nodes = 0;
  for (const auto& row : stats.per_depth) nodes += row.source_nodes;
  // What OcTree::memoryUsage() says of the tree these records make: the tree object (what an
  // empty tree reports), every node, and each inner node's array of eight child pointers.
  const std::size_t memory = OcTree(resolution_m).memoryUsage() + nodes * sizeof(OcTreeNode) +
                             inner * sizeof(OcTreeNode* [8]);
  finishRows(stats, memory, multimap.memoryUsage());
}

void addSourceStats(MultimapStats& stats, double resolution_m,
                    const std::vector<std::size_t>& source_nodes,
                    const std::vector<std::size_t>& source_leaves, std::size_t source_memory,
                    const OcTree& multimap, const ProgressCallback& progress) {
  initRows(stats, resolution_m);
  ProgressTicker ticker(progress, multimap.size(), "nodes", 65536);
  for (std::size_t d = 0; d < stats.per_depth.size() && d < source_nodes.size(); ++d) {
    stats.per_depth[d].source_nodes = source_nodes[d];
    stats.per_depth[d].source_leaves = source_leaves.at(d);
  }
  if (multimap.getRoot())
    countDepths(multimap, multimap.getRoot(), 0, stats.per_depth, false, ticker);
  finishRows(stats, source_memory, multimap.memoryUsage());
}

std::string formatMultimapTable(const MultimapStats& stats) {
  std::ostringstream out;
  char line[200];
  std::snprintf(line, sizeof line, "%5s  %12s  %14s  %14s  %10s  %15s\n", "depth", "voxel [mm]",
                "source nodes", "Multimap nodes", "reduction", "Multimap leaves");
  out << line;
  for (const auto& row : stats.per_depth) {
    if (row.source_nodes == 0 && row.multimap_nodes == 0) continue;
    char reduction[32] = "-";
    if (stats.has_source && row.source_nodes > 0)
      std::snprintf(reduction, sizeof reduction, "%.1f %%", row.reduction_percent);
    char source[32] = "-";
    if (stats.has_source) std::snprintf(source, sizeof source, "%zu", row.source_nodes);
    std::snprintf(line, sizeof line, "%5d  %12.1f  %14s  %14zu  %10s  %15zu\n", row.depth,
                  row.voxel_size_m * 1000.0, source, row.multimap_nodes, reduction,
                  row.multimap_leaves);
    out << line;
  }
  if (stats.has_source) {
    std::snprintf(line, sizeof line, "%5s  %12s  %14zu  %14zu  %10s  %15zu\n", "all", "",
                  stats.source_nodes, stats.multimap_nodes, "", stats.multimap_leaves);
    out << line;
    std::snprintf(line, sizeof line, "memory: source %.2f MB, multimap %.2f MB (%.1f %%)\n",
                  static_cast<double>(stats.source_memory_bytes) / 1e6,
                  static_cast<double>(stats.multimap_memory_bytes) / 1e6,
                  stats.source_memory_bytes == 0
                      ? 0.0
                      : 100.0 * static_cast<double>(stats.multimap_memory_bytes) /
                            static_cast<double>(stats.source_memory_bytes));
    out << line;
  }
  std::snprintf(line, sizeof line, "build time: %.3f ms, cut leaves %zu\n",
                stats.build_time_s * 1000.0, stats.cut_leaves);
  out << line;
  return out.str();
}

}  // namespace cellmap::multimap
