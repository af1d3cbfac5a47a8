#include "stages/filtering/filtering_stages.hpp"

#include "pipeline/core/plausibility.hpp"
#include "stages/filtering/crop_box.hpp"
#include "stages/filtering/outlier_removal.hpp"
#include "stages/filtering/profile_spikes.hpp"
#include "stages/filtering/voxel_grid.hpp"

namespace cellmap {
namespace {

std::vector<Port> cloudPort() { return {port<SensorCloud>("cloud")}; }

void requireCloud(const SensorCloud& cloud, const char* stage) {
  if (cloud.empty())
    throw InputError(std::string(stage) +
                     " got an empty cloud: an earlier stage removed every point");
}

class CropBoxStage final : public Stage {
 public:
  struct Config {
    CropBoxOptions options;
    void visit(FieldVisitor& v) {
      v.point("min", options.min, "lower corner of the box, world frame");
      v.point("max", options.max, "upper corner of the box, world frame");
      v.flag("negative", options.negative, "keep the points outside the box instead");
    }
    void check(ConfigCheck& c) const { checkOptions(c, options); }
  };
  explicit CropBoxStage(Config config) : config_(std::move(config)) {}
  std::vector<Port> inputs() const override { return cloudPort(); }
  std::vector<Port> outputs() const override { return cloudPort(); }

  void run(StageContext& ctx) override {
    const auto& in = ctx.artifacts().get<SensorCloud>("cloud");
    requireCloud(in, "filter.crop_box");
    CropBoxResult result = cropBox(in, config_.options);
    ctx.stats()["points_removed"] = result.points_removed;
    if (result.cloud.empty())
      ctx.warn("filter.crop_box removed every point: is the box where the scan is?");
    ctx.artifacts().put("cloud", std::move(result.cloud));
  }

 private:
  Config config_;
};

class VoxelGridStage final : public Stage {
 public:
  struct Config {
    VoxelGridOptions options;
    int min_points = 1;
    void visit(FieldVisitor& v) {
      v.length("leaf_size", options.leaf_size_m,
               "edge of a voxel; one point (the centroid) is kept per voxel", Range::positive());
      v.integer("min_points_per_voxel", min_points, "voxels with fewer points are dropped",
                Range::atLeast(1));
      options.min_points_per_voxel = static_cast<std::size_t>(min_points);
    }
    void check(ConfigCheck& c) const { checkOptions(c, options); }
  };
  explicit VoxelGridStage(Config config) : config_(std::move(config)) {}
  std::vector<Port> inputs() const override { return cloudPort(); }
  std::vector<Port> outputs() const override { return cloudPort(); }

  void run(StageContext& ctx) override {
    const auto& in = ctx.artifacts().get<SensorCloud>("cloud");
    requireCloud(in, "filter.voxel_grid");
    VoxelGridResult result = voxelGrid(in, config_.options, ctx.progressCallback());
    const std::string became =
        std::to_string(in.size()) + " points became " + std::to_string(result.cloud.size());
    if (const auto w = coarseVoxel(config_.options.leaf_size_m, largestExtent(in.points),
                                   "filter.voxel_grid leaf_size", became))
      ctx.warn(*w);
    else if (result.cloud.size() < 1000 && result.cloud.size() * 100 < in.size())
      // Fewer than 1 % kept, and too few to map: the leaf was most likely typed in m for mm.
      ctx.warn("filter.voxel_grid leaf_size " + lengthText(config_.options.leaf_size_m) +
               " kept under 1 % of the cloud (" + became + "); was " +
               lengthText(config_.options.leaf_size_m * 1e-3) + " meant?");
    ctx.stats()["voxels_occupied"] = result.voxels_occupied;
    ctx.stats()["voxels_kept"] = result.voxels_kept;
    ctx.stats()["points_in_dropped_voxels"] = result.points_in_dropped_voxels;
    ctx.stats()["blocks"] = result.blocks;
    ctx.artifacts().put("cloud", std::move(result.cloud));
  }

 private:
  Config config_;
};

class StatisticalOutlierStage final : public Stage {
 public:
  struct Config {
    StatisticalOutlierOptions options;
    void visit(FieldVisitor& v) {
      v.integer("mean_k", options.mean_k, "neighbours whose mean distance is taken per point",
                Range::atLeast(1));
      v.number("stddev_mul", options.stddev_mul,
               "removed when that mean exceeds the cloud's by this many standard deviations",
               Range::positive());
    }
    void check(ConfigCheck& c) const { checkOptions(c, options); }
  };
  explicit StatisticalOutlierStage(Config config) : config_(std::move(config)) {}
  std::vector<Port> inputs() const override { return cloudPort(); }
  std::vector<Port> outputs() const override { return cloudPort(); }

  void run(StageContext& ctx) override {
    const auto& in = ctx.artifacts().get<SensorCloud>("cloud");
    requireCloud(in, "filter.statistical_outlier");
    OutlierRemovalResult result =
        statisticalOutlierRemoval(in, config_.options, ctx.progressCallback());
    ctx.stats()["points_removed"] = result.points_removed;
    ctx.artifacts().put("cloud", std::move(result.cloud));
  }

 private:
  Config config_;
};

class RadiusOutlierStage final : public Stage {
 public:
  struct Config {
    RadiusOutlierOptions options;
    void visit(FieldVisitor& v) {
      v.length("radius", options.radius_m, "radius of the neighbourhood", Range::positive());
      v.integer("min_neighbours", options.min_neighbours,
                "a point with fewer other points within radius is removed", Range::atLeast(1));
    }
    void check(ConfigCheck& c) const { checkOptions(c, options); }
  };
  explicit RadiusOutlierStage(Config config) : config_(std::move(config)) {}
  std::vector<Port> inputs() const override { return cloudPort(); }
  std::vector<Port> outputs() const override { return cloudPort(); }

  void run(StageContext& ctx) override {
    const auto& in = ctx.artifacts().get<SensorCloud>("cloud");
    requireCloud(in, "filter.radius_outlier");
    OutlierRemovalResult result = radiusOutlierRemoval(in, config_.options, ctx.progressCallback());
    ctx.stats()["points_removed"] = result.points_removed;
    if (result.cloud.empty())
      ctx.warn("filter.radius_outlier removed every point: is the radius below the point spacing?");
    ctx.artifacts().put("cloud", std::move(result.cloud));
  }

 private:
  Config config_;
};

class ProfileSpikesStage final : public Stage {
 public:
  struct Config {
    ProfileSpikeOptions options;
    void visit(FieldVisitor& v) {
      v.length("threshold", options.threshold_m,
               "a run this far in range from both sides' continuation is an artefact",
               Range::positive());
      v.integer("max_run", options.max_run, "longest run of points judged as one artefact",
                Range::atLeast(1));
      v.length("max_gap", options.max_gap_m,
               "points farther apart along the laser line are not neighbours", Range::positive());
      v.flag("remove_isolated", options.remove_isolated,
             "also remove pieces of at most max_run points between gaps");
    }
    void check(ConfigCheck& c) const { checkOptions(c, options); }
  };
  explicit ProfileSpikesStage(Config config) : config_(std::move(config)) {}
  std::vector<Port> inputs() const override { return cloudPort(); }
  std::vector<Port> outputs() const override { return cloudPort(); }

  void run(StageContext& ctx) override {
    const auto& in = ctx.artifacts().get<SensorCloud>("cloud");
    requireCloud(in, "filter.profile_spikes");
    if (in.origins != RayOrigins::SensorPoses)
      throw InputError(
          "filter.profile_spikes: the cloud (a world cloud, origins: " +
          std::string(rayOriginsName(in.origins)) +
          ") has no sensor orientation per profile, and the filter reads each profile in its "
          "sensor's frame; use filter.statistical_outlier or filter.radius_outlier on it");
    ProfileSpikeResult result = profileSpikes(in, config_.options);
    ctx.stats()["spikes"] = result.spikes;
    ctx.stats()["mixed_pixels"] = result.mixed_pixels;
    ctx.stats()["isolated"] = result.isolated;
    ctx.stats()["points_removed"] = result.spikes + result.mixed_pixels + result.isolated;
    ctx.stats()["profiles"] = result.profiles;
    ctx.artifacts().put("cloud", std::move(result.cloud));
  }

 private:
  Config config_;
};

}  // namespace

void registerFilteringStages(Registry& registry) {
  registry.add(stageInfo<CropBoxStage>("filter.crop_box",
                                       "keeps the points inside (or outside) a world-frame box"));
  registry.add(stageInfo<VoxelGridStage>(
      "filter.voxel_grid",
      "one point per voxel (PCL VoxelGrid centroid), with the ray of the nearest input point"));
  registry.add(stageInfo<StatisticalOutlierStage>(
      "filter.statistical_outlier",
      "removes points whose mean neighbour distance is unusually large (PCL "
      "StatisticalOutlierRemoval)"));
  registry.add(stageInfo<RadiusOutlierStage>(
      "filter.radius_outlier",
      "removes points with too few neighbours within a radius (PCL RadiusOutlierRemoval)"));
  registry.add(stageInfo<ProfileSpikesStage>(
      "filter.profile_spikes",
      "line-laser artefacts along each profile: spikes and mixed pixels at depth jumps (run it "
      "before any voxel grid)"));
}

}  // namespace cellmap
