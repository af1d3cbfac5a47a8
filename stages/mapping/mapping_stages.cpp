#include "stages/mapping/mapping_stages.hpp"

#include "stages/mapping/octomap_insert.hpp"
#include "stages/mapping/octree_stats.hpp"

namespace cellmap {
namespace {

/// map.octomap: every profile's points inserted with rays from that profile's sensor origin.
class OctomapStage final : public Stage {
 public:
  struct Config {
    OctomapOptions options;
    void visit(FieldVisitor& v) {
      v.length("resolution", options.resolution_m, "leaf voxel edge (the paper: 3.2 mm)",
               Range::positive());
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
             "update inner nodes once at the end instead of per profile (same tree, faster)");
      v.flag("discretize", options.discretize,
             "one ray per distinct end voxel of a profile (faster, fewer hits)");
      v.flag("prune", options.prune, "collapse nodes whose eight children are equal leaves");
    }
    void check(ConfigCheck& c) const { checkOptions(c, options); }
  };
  explicit OctomapStage(Config config) : config_(std::move(config)) {}
  std::vector<Port> inputs() const override { return {port<SensorCloud>("cloud")}; }
  std::vector<Port> outputs() const override { return {port<octomap::OcTree>("octree")}; }

  void run(StageContext& ctx) override {
    const auto& cloud = ctx.artifacts().get<SensorCloud>("cloud");
    if (cloud.empty()) throw InputError("map.octomap got an empty cloud: there is nothing to map");
    OctomapResult result =
        buildOctree(cloud, config_.options, [&ctx](std::size_t done, std::size_t total) {
          ctx.progress(total ? static_cast<double>(done) / static_cast<double>(total) : 1.0);
        });
    const auto& s = result.stats;
    auto& stats = ctx.stats();
    stats["profiles_inserted"] = s.profiles_inserted;
    stats["profiles_empty"] = s.profiles_empty;
    stats["points_inserted"] = s.points_inserted;
    stats["points_beyond_range"] = s.points_beyond_range;
    stats["points_per_second"] = s.points_per_second;
    const OctreeStats tree_stats = octreeStats(*result.tree);
    stats["octree"] = toJson(tree_stats);
    if (s.points_beyond_range * 10 > s.points_inserted)
      ctx.warn(
          std::to_string(s.points_beyond_range) + " of " + std::to_string(s.points_inserted) +
          " points lie beyond max_range: their rays were cut and their ends not marked occupied");
    if (tree_stats.occupied_leaves == 0)
      ctx.warn(
          "no voxel is occupied in the map: check max_range, prob_hit and occupancy_threshold");
    ctx.artifacts().put("octree", std::shared_ptr<octomap::OcTree>(std::move(result.tree)));
  }

 private:
  Config config_;
};

}  // namespace

void registerMappingStages(Registry& registry) {
  registry.add(stageInfo<OctomapStage>("map.octomap",
                                       "inserts the cloud into an OctoMap profile by profile, "
                                       "carving free space along the true rays"));
}

}  // namespace cellmap
