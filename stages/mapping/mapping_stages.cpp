#include "stages/mapping/mapping_stages.hpp"

#include "pipeline/core/plausibility.hpp"
#include "pipeline/mpi/ranks.hpp"
#include "stages/mapping/endpoint_insert.hpp"
#include "stages/mapping/octomap_insert.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/mapping/octree_stats.hpp"
#include "stages/mapping/rank_insert.hpp"
#include "stages/mapping/tile_folder.hpp"
#include "stages/mapping/tiled_insert.hpp"

namespace cellmap {
namespace {

/// A resolution typed in the wrong unit (0.2 m for 0.2 mm) maps the cloud into a handful of
/// voxels and exits 0: say so.
void warnIfCoarse(StageContext& ctx, double resolution_m, const std::string& key) {
  const auto& cloud = ctx.artifacts().get<SensorCloud>("cloud");
  if (const auto w = coarseVoxel(resolution_m, largestExtent(cloud.points), key,
                                 "the map will hold only a few voxels across it"))
    ctx.warn(*w);
}

/// The tiled method's counts in a stage's stats.
void tiledStats(const OctomapInsertStats& s, nlohmann::json& stats) {
  stats["tile_depth"] = s.tile_depth;
  stats["tiles"] = s.tiles;
  stats["voxel_updates"] = s.voxel_updates;
  stats["growing_prunes"] = s.growing_prunes;
  stats["growing_pruned_nodes"] = s.growing_pruned_nodes;
}

/// A map.* stage's run: `build(cloud, progress)` on the `cloud` artifact, its statistics and
/// warnings, its tree as the `octree` artifact. `beyond_range_effect` says what happened to the
/// points beyond max_range.
template <class Build>
void mapCloud(StageContext& ctx, const std::string& stage, const Build& build,
              const std::string& beyond_range_effect) {
  const auto& cloud = ctx.artifacts().get<SensorCloud>("cloud");
  if (cloud.empty()) throw InputError(stage + " got an empty cloud: there is nothing to map");
  OctomapResult result = build(cloud, [&ctx](std::size_t done, std::size_t total) {
    ctx.progress(done, total, "profiles");
  });
  const auto& s = result.stats;
  auto& stats = ctx.stats();
  stats["profiles_inserted"] = s.profiles_inserted;
  stats["profiles_empty"] = s.profiles_empty;
  stats["points_inserted"] = s.points_inserted;
  stats["points_beyond_range"] = s.points_beyond_range;
  stats["points_per_second"] = s.points_per_second;
  if (s.tiles > 0) tiledStats(s, stats);
  const OctreeStats tree_stats = octreeStats(*result.tree);
  stats["octree"] = toJson(tree_stats);
  if (s.points_beyond_range * 10 > s.points_inserted)
    ctx.warn(std::to_string(s.points_beyond_range) + " of " + std::to_string(s.points_inserted) +
             " points lie beyond max_range: " + beyond_range_effect);
  if (tree_stats.occupied_leaves == 0)
    ctx.warn("no voxel is occupied in the map: check max_range, prob_hit and occupancy_threshold");
  ctx.artifacts().put("octree", std::shared_ptr<octomap::OcTree>(std::move(result.tree)));
}

/// map.octomap's rays need their origins.
void requireRays(const SensorCloud& cloud) {
  requireOrigins(cloud, "map.octomap",
                 "carves free space along the ray from each point's sensor origin",
                 "map it with map.endpoints (occupied voxels only, no rays)");
}

/// map.endpoints' max_range is measured from the origins.
void requireRangeOrigins(const SensorCloud& cloud, double max_range_m) {
  if (max_range_m > 0.0)
    requireOrigins(cloud, "map.endpoints", "measures max_range from each point's sensor origin",
                   "leave max_range unset");
}

/// The report's account of an insertion over the ranks.
nlohmann::json ranksJson(const RanksResult& r) {
  nlohmann::json out;
  out["ranks"] = r.ranks.size();
  out["seconds_estimate"] = r.seconds_estimate;
  out["seconds_merge"] = r.seconds_merge;
  out["per_rank"] = nlohmann::json::array();
  for (std::size_t i = 0; i < r.ranks.size(); ++i) {
    const RankShare& s = r.ranks[i];
    out["per_rank"].push_back({{"rank", i},
                               {"tiles", s.tiles},
                               {"estimated_updates", s.estimated_updates},
                               {"voxel_updates", s.voxel_updates},
                               {"rays_cast", s.rays_cast},
                               {"bytes_sent", s.bytes_sent},
                               {"seconds", s.seconds}});
  }
  return out;
}

/// map.octomap: every profile's points inserted with rays from that profile's sensor origin.
class OctomapStage final : public Stage {
 public:
  struct Config {
    OctomapOptions options;
    std::string method = "tiled";
    void visit(FieldVisitor& v) {
      v.length("resolution", options.resolution_m, "leaf voxel edge (the paper: 3.2 mm)",
               Range::closed(kMinResolution_m, kMaxResolution_m));
      v.length("max_range", options.max_range_m,
               "rays are cut at this length, their end not marked occupied; <= 0: unlimited");
      v.number("prob_hit", options.prob_hit, "occupancy probability of a hit update",
               Range::open(0.5, 1.0));
      v.number("prob_miss", options.prob_miss, "occupancy probability of a pass-through update",
               Range::open(0.0, 0.5));
      v.number("clamping_min", options.clamping_min,
               "lower clamping bound of a voxel's probability", Range::open(0.0, 1.0));
      v.number("clamping_max", options.clamping_max,
               "upper clamping bound of a voxel's probability", Range::open(0.0, 1.0));
      v.number("occupancy_threshold", options.occupancy_threshold,
               "probability above which a voxel is occupied", Range::open(0.0, 1.0));
      v.flag("lazy_eval", options.lazy_eval,
             "stock method: update inner nodes once at the end instead of per profile (same "
             "tree, faster); the parallel and tiled methods always do");
      v.flag("discretize", options.discretize,
             "one ray per distinct end voxel of a profile (faster, fewer hits)");
      v.flag("prune", options.prune, "collapse nodes whose eight children are equal leaves");
      v.choice("method", method, {"parallel", "stock", "tiled"},
               "tiled: the updates split by tile (octree nodes at tile_depth), every tile "
               "applying its share in profile order, the tiles on `threads` threads, then merged; "
               "parallel: ray keys on `threads` threads, applied in profile order on one; stock: "
               "one OctoMap insertPointCloud per profile (the baseline); the same tree");
      v.integer("threads", options.threads,
                "threads of the parallel and tiled methods; 0: one per core (at most 1024)",
                Range::closed(0, kMaxThreads));
      v.integer("tile_depth", options.tile_depth,
                "tiled method: depth of the tiles, 0 (one tile) to 16 (one voxel each); -1: "
                "chosen so that about 16 tiles span the cloud (4 per thread beyond 4 threads)",
                Range::closed(-1, kMaxTileDepth));
      v.choice("output", output, {"tree", "tiles"},
               "tree: the map, for the later stages; tiles: the tiled method's tiles written as "
               "OUT/tiles/ (a tile folder: `cellmap merge`, `stats`, `multimap` read it) and no "
               "map held whole, so no later stage may need the map");
      options.method = method == "stock"   ? InsertMethod::Stock
                       : method == "tiled" ? InsertMethod::Tiled
                                           : InsertMethod::Parallel;
    }
    void check(ConfigCheck& c) const {
      checkOptions(c, options);
      c.require(output == "tree" || options.method == InsertMethod::Tiled, "output",
                "tiles needs method: tiled (only the tiled method grows the map as tiles)");
    }
    std::string output = "tree";
  };
  explicit OctomapStage(Config config) : config_(std::move(config)) {}
  std::vector<Port> inputs() const override { return {port<SensorCloud>("cloud")}; }
  /// With output: tiles no map is produced: a later stage that reads one is refused when the
  /// plan is read ("needs the octree 'octree', which no earlier stage produces").
  std::vector<Port> outputs() const override {
    if (config_.output == "tiles") return {};
    return {port<octomap::OcTree>("octree")};
  }

  /// A cloud known to have no origins is refused when the plan is read, not after the load.
  void preflight(PreflightContext& ctx) const override {
    if (ctx.known().has("cloud")) requireRays(ctx.known().get<SensorCloud>("cloud"));
  }

  void run(StageContext& ctx) override {
    requireRays(ctx.artifacts().get<SensorCloud>("cloud"));
    if (ranks::size() > 1) return runOnRanks(ctx);
    warnIfCoarse(ctx, config_.options.resolution_m, "map.octomap resolution");
    if (config_.output == "tiles") {
      writeTiles(ctx);
      return;
    }
    mapCloud(
        ctx, "map.octomap",
        [this](const SensorCloud& cloud, const OctomapProgress& progress) {
          return buildOctree(cloud, config_.options, progress);
        },
        "their rays were cut and their ends not marked occupied");
  }

  /// Under mpirun the tiles are shared among the ranks, whatever the method (the same tree).
  [[nodiscard]] bool spreadsOverRanks() const override { return true; }

 private:
  void runOnRanks(StageContext& ctx) {
    const bool tiles = config_.output == "tiles";
    if (ranks::rank() != 0) {
      // The same cloud as rank 0's; this rank's tiles go to rank 0 (or into rank 0's tile
      // folder), which does the rest.
      (void)buildOctreeOnRanks(ctx.artifacts().get<SensorCloud>("cloud"), config_.options, {},
                               tiles);
      return;
    }
    warnIfCoarse(ctx, config_.options.resolution_m, "map.octomap resolution");
    if (tiles) {
      const auto& cloud = ctx.artifacts().get<SensorCloud>("cloud");
      if (cloud.empty())
        throw InputError("map.octomap got an empty cloud: there is nothing to map");
      const RanksResult r = buildOctreeOnRanks(
          cloud, config_.options,
          [&ctx](std::size_t done, std::size_t total) { ctx.progress(done, total, "profiles"); },
          true, ctx.output("tiles"));
      auto& stats = ctx.stats();
      tiledStats(r.octree.stats, stats);
      stats["points_beyond_range"] = r.octree.stats.points_beyond_range;
      stats["ranks"] = ranksJson(r);
      return;
    }
    nlohmann::json shares;
    mapCloud(
        ctx, "map.octomap",
        [&](const SensorCloud& cloud, const OctomapProgress& progress) {
          RanksResult r = buildOctreeOnRanks(cloud, config_.options, progress);
          shares = ranksJson(r);
          return std::move(r.octree);
        },
        "their rays were cut and their ends not marked occupied");
    ctx.stats()["ranks"] = std::move(shares);
  }

  /// output: tiles: the tiles into OUT/tiles/, never merged here.
  void writeTiles(StageContext& ctx) const {
    const auto& cloud = ctx.artifacts().get<SensorCloud>("cloud");
    if (cloud.empty()) throw InputError("map.octomap got an empty cloud: there is nothing to map");
    const OctomapOptions& o = config_.options;
    const ProfileGroups groups = checkedGroups(cloud, o.resolution_m);
    const auto model = emptyTree(o);
    OctomapInsertStats s;
    const tiles::TileSet set = insertTiledTiles(
        cloud, groups, o, o.max_range_m, *model, s,
        [&ctx](std::size_t done, std::size_t total) { ctx.progress(done, total, "profiles"); });
    tiles::writeTileFolder(*model, set, static_cast<unsigned>(s.tile_depth),
                           o.prune || !o.lazy_eval, ctx.output("tiles"));
    auto& stats = ctx.stats();
    tiledStats(s, stats);
    stats["points_beyond_range"] = s.points_beyond_range;
  }

  Config config_;
};

/// map.endpoints: the voxel of every point marked occupied; no rays, no free space.
class EndpointsStage final : public Stage {
 public:
  struct Config {
    EndpointOptions options;
    void visit(FieldVisitor& v) {
      v.length("resolution", options.resolution_m, "leaf voxel edge",
               Range::closed(kMinResolution_m, kMaxResolution_m));
      v.length("max_range", options.max_range_m,
               "points farther than this from their sensor are dropped; <= 0: unlimited");
      v.number("prob_hit", options.prob_hit, "occupancy probability of a hit update",
               Range::open(0.5, 1.0));
      v.number("clamping_max", options.clamping_max,
               "upper clamping bound of a voxel's probability", Range::open(0.5, 1.0));
      v.number("occupancy_threshold", options.occupancy_threshold,
               "probability above which a voxel is occupied", Range::open(0.0, 1.0));
      v.flag("prune", options.prune, "collapse nodes whose eight children are equal leaves");
    }
    void check(ConfigCheck& c) const { checkOptions(c, options); }
  };
  explicit EndpointsStage(Config config) : config_(std::move(config)) {}
  std::vector<Port> inputs() const override { return {port<SensorCloud>("cloud")}; }
  std::vector<Port> outputs() const override { return {port<octomap::OcTree>("octree")}; }

  void preflight(PreflightContext& ctx) const override {
    if (ctx.known().has("cloud"))
      requireRangeOrigins(ctx.known().get<SensorCloud>("cloud"), config_.options.max_range_m);
  }

  void run(StageContext& ctx) override {
    requireRangeOrigins(ctx.artifacts().get<SensorCloud>("cloud"), config_.options.max_range_m);
    warnIfCoarse(ctx, config_.options.resolution_m, "map.endpoints resolution");
    mapCloud(
        ctx, "map.endpoints",
        [this](const SensorCloud& cloud, const OctomapProgress& progress) {
          return buildEndpointOctree(cloud, config_.options, progress);
        },
        "they were not marked");
  }

 private:
  Config config_;
};

}  // namespace

void registerMappingStages(Registry& registry) {
  registry.add(stageInfo<OctomapStage>("map.octomap",
                                       "inserts the cloud into an OctoMap profile by profile, "
                                       "carving free space along the true rays"));
  registry.add(stageInfo<EndpointsStage>(
      "map.endpoints",
      "occupied-only: marks the voxel of every point, casts no rays and carves no free space "
      "(over a hundred times faster; unknown is not free: for users who need the obstacles "
      "alone)"));
}

}  // namespace cellmap
