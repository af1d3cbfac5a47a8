#pragma once
/// map.octomap spread over the ranks of `mpirun -np N cellmap run` (README "Bigger than one
/// machine"). Every rank holds the whole cloud (the stages before map.octomap ran on each) and:
///   1. estimates the work per tile and shares the tiles out (tile_owners.hpp: every rank computes
///      the same owners, nothing is sent for it);
///   2. grows only its own tiles (growTiles() with its TileOwners: only the rays that can reach
///      one of them are cast, only its tiles' updates applied), on its threads;
///   3. hands its finished tiles on (deliverTiles()): ranks other than 0 send their tiles' .ot node
///      records to rank 0, which splices them with its own into the tree OctoMap would have
///      built (tiled_insert.hpp says why it is the same tree; tested byte for byte).
/// A rank that fails in the insertion sends its error instead of its tiles; rank 0 receives from
/// every rank before it throws the first error (naming the rank and the tile), so no rank is left
/// waiting.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/core/sensor_cloud.hpp"
#include "stages/mapping/octomap_insert.hpp"
#include "stages/mapping/tile_tree.hpp"

namespace cellmap {

/// One rank's part of the insertion, as rank 0 reports it.
struct RankShare {
  std::size_t tiles = 0;           ///< tiles it grew (holding a voxel)
  double estimated_updates = 0.0;  ///< the coarse pass's estimate of its voxel updates
  std::size_t voxel_updates = 0;   ///< the voxel updates it applied
  std::size_t rays_cast = 0;       ///< of the cloud's rays, those that may reach its tiles
  std::size_t bytes_sent = 0;      ///< its tiles' records sent to rank 0 (0 for rank 0)
  double seconds = 0.0;            ///< its wall time from the estimate to its tiles finished
};

/// The insertion across ranks.
struct RanksResult {
  OctomapResult octree;           ///< rank 0: the whole tree; other ranks: no tree
  std::vector<RankShare> ranks;   ///< rank 0: every rank's share; other ranks: empty
  double seconds_estimate = 0.0;  ///< the coarse pass and the owners
  double seconds_merge = 0.0;     ///< rank 0: receiving, reading and splicing the tiles
};

/// buildOctree() spread over the ranks of this run (ranks::size() > 1; every rank calls it with
/// the same cloud and options): the tiled method whatever options.method says (the same tree).
/// Throws on rank 0 the first rank's error, naming the rank (and the tile it was on).
///
/// With `tiles` (map.octomap output: tiles; every rank passes it) no rank holds the merged map:
/// rank 0 sends `tiles_dir` (its output folder's tiles/, on a file system every rank sees) to the
/// others, every rank writes its own tiles there as writer `rank` of `size` (tile_folder.hpp) and
/// reports its share (or its error) to rank 0, which returns no tree. The folder is complete once
/// rank 0 returns; other ranks' `tiles_dir` is ignored.
[[nodiscard]] RanksResult buildOctreeOnRanks(const SensorCloud& cloud,
                                             const OctomapOptions& options,
                                             const OctomapProgress& progress = {},
                                             bool tiles = false,
                                             const std::filesystem::path& tiles_dir = {});

/// What a rank other than 0 does with its finished tiles: sends their records and its share to
/// rank 0, or (`folder` not empty) writes them into that tile folder and sends only its share.
/// Returns the bytes sent.
std::size_t deliverTiles(tiles::TileSet&& tiles, const octomap::OcTree& model,
                         const RankShare& share, unsigned depth, bool prune,
                         const std::filesystem::path& folder);

}  // namespace cellmap
