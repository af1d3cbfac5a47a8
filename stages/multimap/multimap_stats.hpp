#pragma once
/// Statistics of a Multimap beside its source: the paper's Table 1 (nodes per depth), leaves per
/// voxel size, memory, build time. A plain struct; the stage turns it into JSON.
#include <octomap/OcTree.h>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/core/progress_callback.hpp"

namespace cellmap::multimap {

struct Multimap;

/// One depth of source and Multimap.
struct MultimapDepthRow {
  int depth = 0;
  double voxel_size_m = 0.0;        ///< node edge at this depth
  std::size_t source_nodes = 0;     ///< nodes of the source at this depth (inner and leaves)
  std::size_t multimap_nodes = 0;   ///< nodes of the Multimap at this depth
  std::size_t source_leaves = 0;    ///< leaves of the source at this depth
  std::size_t multimap_leaves = 0;  ///< leaves of the Multimap at this depth (per voxel size)
  double reduction_percent = 0.0;   ///< 100·(1 − multimap/source); 0 where the source has none
};

struct MultimapStats {
  double resolution_m = 0.0;
  std::vector<MultimapDepthRow> per_depth;  ///< depths 0..16, all of them
  bool has_source = false;                  ///< whether the source columns and memory are filled in
  std::size_t source_nodes = 0;
  std::size_t multimap_nodes = 0;
  std::size_t source_leaves = 0;
  std::size_t multimap_leaves = 0;
  std::size_t source_memory_bytes = 0;      ///< source.memoryUsage()
  std::size_t multimap_memory_bytes = 0;    ///< multimap.memoryUsage()
  std::size_t cut_leaves = 0;               ///< Multimap leaves that stand for a source subtree
  std::size_t unknown_occupied_leaves = 0;  ///< cut leaves made occupied by `unknown: occupied`
  std::size_t stale_subtrees = 0;  ///< cut subtrees whose source inner value had to be recomputed
  double build_time_s = 0.0;       ///< wall time of the build itself
};

/// Adds the source columns, totals, reductions and memory to `stats` (one pass over the source
/// and the Multimap: O(source nodes), deliberately not part of the timed build). `progress`
/// counts the nodes of both.
void addSourceStats(MultimapStats& stats, const octomap::OcTree& source,
                    const octomap::OcTree& multimap, const ProgressCallback& progress = {});

/// The same from an OctoMap binary file's node records (BinaryOctree::data(), validated), without
/// the source tree: the nodes and leaves per depth the tree read from them has, and the memory
/// its memoryUsage() reports. `source_nodes` (the header's count) only scales the progress.
void addSourceStatsFromBinary(MultimapStats& stats, std::string_view data, double resolution_m,
                              std::size_t source_nodes, const octomap::OcTree& multimap,
                              const ProgressCallback& progress = {});

/// The same from the source's nodes and leaves per depth (0..16) and its memoryUsage(), counted
/// elsewhere (a tile folder's statistics, one tile at a time).
void addSourceStats(MultimapStats& stats, double resolution_m,
                    const std::vector<std::size_t>& source_nodes,
                    const std::vector<std::size_t>& source_leaves, std::size_t source_memory,
                    const octomap::OcTree& multimap, const ProgressCallback& progress = {});

/// A text table like the paper's Table 1: depth, voxel size, source nodes, Multimap nodes,
/// reduction in %, Multimap leaves; then totals, memory and build time.
[[nodiscard]] std::string formatMultimapTable(const MultimapStats& stats);

}  // namespace cellmap::multimap
