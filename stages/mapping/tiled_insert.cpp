#include "stages/mapping/tiled_insert.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <new>
#include <sstream>
#include <unordered_map>
#include <utility>
#include <vector>

#include "pipeline/core/error.hpp"
#include "pipeline/core/parallel_for.hpp"
#include "stages/mapping/octree_splice.hpp"
#include "stages/mapping/scan_update.hpp"

namespace cellmap {

void rayBox(const SensorCloud& cloud, const ProfileGroups& groups, Eigen::Vector3d& lo,
            Eigen::Vector3d& hi) {
  lo = Eigen::Vector3d::Constant(INFINITY);
  hi = -lo;
  for (const Eigen::Vector3f& p : cloud.points) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  for (std::size_t p = 0; p < cloud.profiles.size(); ++p) {
    if (groups.count(p) == 0) continue;
    lo = lo.cwiseMin(cloud.profiles[p].origin());
    hi = hi.cwiseMax(cloud.profiles[p].origin());
  }
}

int autoTileDepth(const SensorCloud& cloud, const ProfileGroups& groups, double resolution_m,
                  std::size_t threads) {
  if (cloud.points.empty()) return 0;
  Eigen::Vector3d lo, hi;
  rayBox(cloud, groups, lo, hi);
  const double across = 4.0 * static_cast<double>(std::max<std::size_t>(threads, 4));
  const double tile_voxels = (hi - lo).maxCoeff() / resolution_m / across;
  if (!(tile_voxels >= 2.0)) return kMaxTileDepth;
  const int log_edge = static_cast<int>(std::floor(std::log2(tile_voxels)));
  return std::clamp(kMaxTileDepth - log_edge, 0, kMaxTileDepth);
}

unsigned tileDepth(const SensorCloud& cloud, const ProfileGroups& groups,
                   const OctomapOptions& options, std::size_t threads) {
  return static_cast<unsigned>(options.tile_depth >= 0
                                   ? options.tile_depth
                                   : autoTileDepth(cloud, groups, options.resolution_m, threads));
}

std::string describeTile(const octomap::OcTree& model, std::uint64_t code, unsigned depth) {
  // The tile's smallest voxel key per axis: its code's bits de-interleaved, shifted to the top.
  const unsigned below = static_cast<unsigned>(kMaxTileDepth) - depth;
  const octomap::OcTreeKey first = unpackKey(code << (1 + 3 * below));
  const double edge = model.getResolution() * static_cast<double>(1u << below);
  std::ostringstream out;
  out << "tile " << code << " at depth " << depth << " (";
  const char* axes[] = {"x", "y", "z"};
  for (unsigned a = 0; a < 3; ++a) {
    const double lo = model.keyToCoord(first[a]) - model.getResolution() / 2.0;
    out << (a > 0 ? ", " : "") << axes[a] << " " << lo << " m to " << lo + edge << " m";
  }
  out << ")";
  return out.str();
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// One profile's updates (sorted, so each tile's share is one run of them) and their runs.
struct ProfileUpdate {
  struct Run {
    std::uint64_t tile;
    std::uint32_t begin, end;
  };
  std::vector<PackedCell> cells;
  std::vector<Run> runs;
  std::size_t beyond_range = 0;
  std::size_t skipped = 0;  ///< rays not cast (TileSelection::mayReach)
};

/// A tile: its subtree (owned until spliced) and the work of the current batch.
struct Tile {
  struct Share {
    std::uint32_t profile;  ///< index into the batch
    std::uint32_t begin, end;
  };
  std::uint64_t code = 0;  ///< the top 3k bits of its voxels' Morton codes
  octomap::OcTreeNode* root = nullptr;
  std::size_t nodes = 0;  ///< in its subtree, root included
  std::vector<Share> shares;
  std::size_t work = 0;       ///< cells in shares
  std::size_t pruned_at = 0;  ///< nodes after it was last pruned while growing
};

/// Every tile's subtree, freed unless spliced into the tree.
struct Tiles {
  std::vector<Tile> tiles;
  std::unordered_map<std::uint64_t, std::uint32_t> index;
  Tiles() = default;
  Tiles(const Tiles&) = delete;
  Tiles& operator=(const Tiles&) = delete;
  ~Tiles() {
    for (Tile& t : tiles) splice::deleteSubtree(t.root);
  }
  std::uint32_t of(std::uint64_t code) {
    const auto [it, inserted] = index.try_emplace(code, static_cast<std::uint32_t>(tiles.size()));
    if (inserted) tiles.push_back(Tile{code, nullptr, 0, {}, 0, 0});
    return it->second;
  }
};

class TiledInsert {
 public:
  TiledInsert(const SensorCloud& cloud, const ProfileGroups& groups, const OctomapOptions& options,
              double max_range, const octomap::OcTree& model, unsigned depth,
              const TileSelection* selection)
      : cloud_(cloud),
        groups_(groups),
        options_(options),
        max_range_(max_range),
        tree_(model),
        threads_(threadCount(options)),
        depth_(depth),
        selection_(selection),
        scratch_(std::min(threads_, std::max<std::size_t>(1, cloud.profiles.size()))) {}

  tiles::TileSet run(OctomapInsertStats& stats, const OctomapProgress& progress) {
    const std::size_t n_profiles = cloud_.profiles.size();
    // A batch: profiles until about kBatchPoints points per thread (for at most 16 threads: a
    // batch's updates are held in memory, ~0.5 kB a point), computed, then applied.
    const std::size_t batch_points =
        (options_.batch_points > 0 ? options_.batch_points : kBatchPoints) *
        std::min<std::size_t>(threads_, 16);
    for (std::size_t first = 0; first < n_profiles;) {
      std::size_t end = first, points = 0;
      while (end < n_profiles && (end == first || points + groups_.count(end) <= batch_points))
        points += groups_.count(end++);
      computeBatch(first, end, stats);
      applyBatch(end - first, stats);
      if (progress)
        for (std::size_t p = first; p < end; ++p) progress(p + 1, n_profiles);
      first = end;
    }
    return finish(stats);
  }

 private:
  static constexpr std::size_t kBatchPoints = 32768;

  /// The updates of profiles [first, end) into batch_[0, end - first), on the threads.
  void computeBatch(std::size_t first, std::size_t end, OctomapInsertStats& stats) {
    const auto t0 = Clock::now();
    if (batch_.size() < end - first) batch_.resize(end - first);
    const unsigned shift = 1 + 3 * (kMaxTileDepth - depth_);
    parallelFor(scratch_.size(), end - first, [&](std::size_t i, std::size_t thread) {
      ProfileUpdate& u = batch_[i];
      const std::size_t p = first + i;
      u.cells.clear();
      u.runs.clear();
      u.beyond_range = 0;
      u.skipped = 0;
      if (groups_.count(p) == 0) return;
      ScanScratch& scratch = scratch_[thread];
      u.beyond_range = gatherProfile(cloud_, groups_, p, max_range_, scratch.points);
      const octomap::point3d origin = sensorOrigin(cloud_.profiles[p]);
      if (selection_ != nullptr) {
        // A ray that reaches none of the kept tiles changes none of their voxels: not cast.
        std::vector<octomap::point3d>& points = scratch.points;
        points.erase(std::remove_if(points.begin(), points.end(),
                                    [&](const octomap::point3d& q) {
                                      return !selection_->mayReach(origin, q);
                                    }),
                     points.end());
        u.skipped = groups_.count(p) - points.size();
      }
      // The rays are cast into the thread's scratch (hot in its cache, and as long as all the
      // rays' keys before deduplication); only the deduplicated updates land in u.cells.
      computeScanUpdate(tree_, scratch.points, origin, max_range_, options_.discretize, scratch,
                        u.cells);
      // Sorted depth first, so a tile's cells are one run.
      for (std::size_t c = 0; c < u.cells.size();) {
        const std::uint64_t tile = u.cells[c] >> shift;
        std::size_t e = c + 1;
        while (e < u.cells.size() && (u.cells[e] >> shift) == tile) ++e;
        u.runs.push_back({tile, static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(e)});
        c = e;
      }
    });
    for (std::size_t i = 0; i < end - first; ++i) {
      stats.points_beyond_range += batch_[i].beyond_range;
      stats.rays_skipped += batch_[i].skipped;
    }
    stats.seconds_rays += since(t0);
  }

  /// Every tile applies its shares of the batch's profiles, in profile order, on the threads.
  void applyBatch(std::size_t profiles, OctomapInsertStats& stats) {
    const auto t0 = Clock::now();
    touched_.clear();
    for (std::uint32_t i = 0; i < profiles; ++i)
      for (const ProfileUpdate::Run& run : batch_[i].runs) {
        if (selection_ != nullptr && !selection_->keep(run.tile)) continue;
        stats.voxel_updates += run.end - run.begin;
        const std::uint32_t t = tiles_.of(run.tile);
        Tile& tile = tiles_.tiles[t];
        if (tile.shares.empty()) touched_.push_back(t);
        tile.shares.push_back({i, run.begin, run.end});
        tile.work += run.end - run.begin;
      }
    // The biggest first, so that no thread is left with a big one at the end.
    std::sort(touched_.begin(), touched_.end(), [this](std::uint32_t a, std::uint32_t b) {
      return tiles_.tiles[a].work > tiles_.tiles[b].work;
    });
    std::atomic<std::size_t> prunes{0}, pruned_nodes{0};
    parallelFor(threads_, touched_.size(), [&](std::size_t i, std::size_t) {
      Tile& tile = tiles_.tiles[touched_[i]];
      try {
        if (selection_ != nullptr) selection_->onTile(tile.code);
        TreeUpdater updater(tree_, tile.root, depth_, tile.nodes);
        for (const Tile::Share& s : tile.shares) {
          const PackedCell* cells = batch_[s.profile].cells.data();
          updater.apply(cells + s.begin, cells + s.end);
        }
      } catch (const Error& e) {
        throw Error(describeTile(tree_, tile.code, depth_) + ": " + e.message(), e.where(),
                    e.exit());
      } catch (const std::bad_alloc&) {
        throw Error(describeTile(tree_, tile.code, depth_) +
                        ": out of memory: the tile's nodes need more memory than this machine has",
                    {}, Exit::Internal);
      }
      tile.shares.clear();
      tile.work = 0;
      // Pruned as it grows when the tree ends pruned (OctomapOptions::tile_prune_nodes).
      if (prune_ && tile.nodes >= options_.tile_prune_nodes && tile.nodes >= 2 * tile.pruned_at) {
        const std::size_t before = tile.nodes;
        tiles::finishSubtree(tree_, tile.root, depth_, kMaxTileDepth + 1, true, tile.nodes);
        tile.pruned_at = tile.nodes;
        prunes += 1;
        pruned_nodes += before - tile.nodes;
      }
    });
    stats.growing_prunes += prunes;
    stats.growing_pruned_nodes += pruned_nodes;
    stats.seconds_apply += since(t0);
  }

  /// Finishes every tile on the threads and hands them over.
  tiles::TileSet finish(OctomapInsertStats& stats) {
    const auto t0 = Clock::now();
    std::vector<Tile>& all = tiles_.tiles;
    parallelFor(threads_, all.size(), [&](std::size_t i, std::size_t) {
      tiles::finishSubtree(tree_, all[i].root, depth_, kMaxTileDepth + 1, prune_, all[i].nodes);
    });
    stats.tile_depth = static_cast<int>(depth_);
    stats.tiles = all.size();
    tiles::TileSet set;
    set.tiles.reserve(all.size());
    for (Tile& tile : all) {
      set.tiles.push_back({tile.code, tile.root, tile.nodes});
      tile.root = nullptr;  // the set owns it from here on
    }
    stats.seconds_finish += since(t0);
    return set;
  }

  const SensorCloud& cloud_;
  const ProfileGroups& groups_;
  const OctomapOptions& options_;
  const double max_range_;
  const octomap::OcTree& tree_;  ///< read only: keys, sensor model
  const std::size_t threads_;
  const unsigned depth_;
  const bool prune_ = options_.prune || !options_.lazy_eval;  ///< whether the tree ends pruned
  const TileSelection* selection_;                            ///< nullptr: every tile
  std::vector<ScanScratch> scratch_;                          ///< one per thread
  std::vector<ProfileUpdate> batch_;
  Tiles tiles_;
  std::vector<std::uint32_t> touched_;  ///< tiles with shares in the batch
};

}  // namespace

tiles::TileSet growTiles(const SensorCloud& cloud, const ProfileGroups& groups,
                         const OctomapOptions& options, double max_range,
                         const octomap::OcTree& model, unsigned depth,
                         const TileSelection* selection, OctomapInsertStats& stats,
                         const OctomapProgress& progress) {
  return TiledInsert(cloud, groups, options, max_range, model, depth, selection)
      .run(stats, progress);
}

void insertTiled(const SensorCloud& cloud, const ProfileGroups& groups,
                 const OctomapOptions& options, double max_range, octomap::OcTree& tree,
                 OctomapInsertStats& stats, const OctomapProgress& progress) {
  const unsigned depth = tileDepth(cloud, groups, options, threadCount(options));
  tiles::TileSet set =
      growTiles(cloud, groups, options, max_range, tree, depth, nullptr, stats, progress);
  const auto t0 = Clock::now();
  tiles::spliceTiles(std::move(set), depth, options.prune || !options.lazy_eval, tree);
  stats.seconds_finish += since(t0);
}

tiles::TileSet insertTiledTiles(const SensorCloud& cloud, const ProfileGroups& groups,
                                const OctomapOptions& options, double max_range,
                                octomap::OcTree& model, OctomapInsertStats& stats,
                                const OctomapProgress& progress) {
  const unsigned depth = tileDepth(cloud, groups, options, threadCount(options));
  return growTiles(cloud, groups, options, max_range, model, depth, nullptr, stats, progress);
}

}  // namespace cellmap
