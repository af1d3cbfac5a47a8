#include "stages/filtering/filtering_stages.hpp"

#include "stages/filtering/crop_box.hpp"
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
    VoxelGridResult result = voxelGrid(in, config_.options);
    ctx.stats()["voxels_occupied"] = result.voxels_occupied;
    ctx.stats()["voxels_kept"] = result.voxels_kept;
    ctx.stats()["points_in_dropped_voxels"] = result.points_in_dropped_voxels;
    ctx.stats()["blocks"] = result.blocks;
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
}

}  // namespace cellmap
