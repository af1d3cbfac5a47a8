#include "stages/multimap/stage/multimap_stages.hpp"

#include "pipeline/atomic_file.hpp"
#include "stages/export/octree_writer.hpp"
#include "stages/mapping/mapping_stages.hpp"

namespace cellmap {

nlohmann::json toJson(const multimap::Multimap& m) {
  const auto& s = m.stats;
  nlohmann::json j;
  j["resolution_m"] = s.resolution_m;
  j["d_min"] = m.plan.d_min;
  j["d_out"] = m.plan.d_out;
  j["voxel_out_m"] = m.plan.voxelSize(m.plan.d_out);
  for (std::size_t i = 0; i < m.plan.area_depths.size(); ++i)
    j["areas"].push_back(
        {{"depth", m.plan.area_depths[i]}, {"voxel_m", m.plan.voxelSize(m.plan.area_depths[i])}});
  for (const auto& r : s.per_depth) {
    if (r.source_nodes == 0 && r.multimap_nodes == 0) continue;
    j["per_depth"].push_back({{"depth", r.depth},
                              {"voxel_m", r.voxel_size_m},
                              {"source_nodes", r.source_nodes},
                              {"multimap_nodes", r.multimap_nodes},
                              {"reduction_percent", r.reduction_percent},
                              {"source_leaves", r.source_leaves},
                              {"multimap_leaves", r.multimap_leaves}});
  }
  j["source_nodes"] = s.source_nodes;
  j["multimap_nodes"] = s.multimap_nodes;
  j["source_leaves"] = s.source_leaves;
  j["multimap_leaves"] = s.multimap_leaves;
  j["source_memory_bytes"] = s.source_memory_bytes;
  j["multimap_memory_bytes"] = s.multimap_memory_bytes;
  j["cut_leaves"] = s.cut_leaves;
  j["unknown_occupied_leaves"] = s.unknown_occupied_leaves;
  j["stale_subtrees"] = s.stale_subtrees;
  j["build_seconds"] = s.build_time_s;
  j["warnings"] = m.warnings;
  return j;
}

namespace {

using multimap::MultimapConfig;

/// multimap.build: the octree cut to the resolution areas around the (world-frame) path.
class BuildStage final : public Stage {
 public:
  struct Config {
    MultimapConfig options;
    std::vector<double> voxels;  ///< 0 = interpolated
    std::string area_test = "intersects";
    std::string unknown = "keep";
    std::string output = "multimap";
    void visit(FieldVisitor& v) {
      v.lengthList("radii", options.radii_m,
                   "radii of the resolution areas around every path segment, innermost first",
                   Range::positive());
      v.length(
          "min_voxel", options.min_voxel_m,
          "requested voxel of the innermost area; the Multimap uses the largest map resolution x "
          "2^k not above it (40 mm on a 3.2 mm map: 25.6 mm; on a 5 mm map: 40 mm)",
          Range::positive());
      v.length("max_voxel", options.max_voxel_m,
               "requested voxel outside every area, rounded down the same way (300 mm on a 3.2 mm "
               "map: 204.8 mm)",
               Range::positive());
      v.lengthList("voxels", voxels,
                   "optional explicit voxel per area (0: interpolated between min and max)",
                   Range::nonNegative());
      v.choice("area_test", area_test, {"intersects", "center"},
               "intersects: a node's cube touches the area (guarantees the tube); center: its "
               "centre lies inside (the paper's point test)");
      v.choice(
          "unknown", unknown, {"keep", "occupied"},
          "keep: unknown stays unknown; occupied: a cut voxel over unscanned space is occupied");
      v.flag("allow_path_outside_map", options.allow_path_outside_map,
             "a path entirely outside the map is a warning (the map at max_voxel), not an error");
      v.text("output", output, "name of the Multimap artifact (several builds in one pipeline)");
      options.voxel_m.clear();
      for (const double s : voxels)
        options.voxel_m.push_back(s > 0 ? std::optional<double>(s) : std::nullopt);
      options.area_test =
          area_test == "center" ? multimap::AreaTest::Center : multimap::AreaTest::Intersects;
      options.unknown =
          unknown == "occupied" ? multimap::UnknownPolicy::Occupied : multimap::UnknownPolicy::Keep;
    }
    void check(ConfigCheck& c) const {
      c.require(voxels.empty() || voxels.size() == options.radii_m.size(), "voxels",
                "must give one voxel per radius (" + std::to_string(options.radii_m.size()) +
                    "), or none");
      c.require(!output.empty(), "output", "must name the artifact");
      checkOptions(c, options);
    }
  };
  explicit BuildStage(Config config) : config_(std::move(config)) {}
  std::vector<Port> inputs() const override {
    return {port<octomap::OcTree>("octree"), port<ProcessPath>("path")};
  }
  std::vector<Port> outputs() const override { return {port<multimap::Multimap>(config_.output)}; }

  void run(StageContext& ctx) override {
    const auto& tree = ctx.artifacts().get<octomap::OcTree>("octree");
    const auto& path = ctx.artifacts().get<ProcessPath>("path");
    if (path.frame == ProcessPath::Frame::Part)
      throw ConfigError(
          "the process path is in the part frame: it needs the part's pose, which a localization "
          "stage (localize.icp or localize.gicp) finds; until one runs before "
          "multimap.build, give profiles.path a world-frame path (frame: world)",
          Location{{}, std::nullopt, "path"});
    multimap::Multimap m = multimap::build(tree, path, config_.options, ctx.progressCallback());
    multimap::addSourceStats(m.stats, tree, *m.tree, ctx.progressCallback());
    for (const auto& w : m.warnings) ctx.warn(w);
    ctx.stats() = toJson(m);
    ctx.artifacts().put(config_.output, std::move(m));
  }

 private:
  Config config_;
};

/// export.multimap: <prefix>.bt, <prefix>.ot and <prefix>_stats.json.
class ExportStage final : public Stage {
 public:
  struct Config {
    std::string input = "multimap";
    std::string prefix = "multimap";
    std::vector<std::string> formats{".bt", ".ot", ".json"};
    void visit(FieldVisitor& v) {
      v.text("input", input, "the Multimap artifact to write");
      v.text("prefix", prefix, "file names: <prefix>.bt, <prefix>.ot, <prefix>_stats.json");
      v.textList("formats", formats, "which of .bt, .ot, .json (the statistics) to write");
    }
    void check(ConfigCheck& c) const {
      c.require(!prefix.empty() && prefix.find('/') == std::string::npos && prefix != "." &&
                    prefix != "..",
                "prefix", "must be a plain file name");
      for (const auto& f : formats)
        c.require(f == ".bt" || f == ".ot" || f == ".json", "formats",
                  "'" + f + "' is not one of .bt, .ot, .json");
    }
  };
  explicit ExportStage(Config config) : config_(std::move(config)) {}
  std::vector<Port> inputs() const override { return {port<multimap::Multimap>(config_.input)}; }
  std::vector<Port> outputs() const override { return {}; }

  void run(StageContext& ctx) override {
    const auto& m = ctx.artifacts().get<multimap::Multimap>(config_.input);
    for (const auto& f : config_.formats) {
      if (f == ".json")
        writeTextAtomically(ctx.output(config_.prefix + "_stats.json"), toJson(m).dump(2) + "\n");
      else
        writeOctree(*m.tree, ctx.output(config_.prefix + f), ctx.progressCallback());
    }
  }

 private:
  Config config_;
};

}  // namespace

void registerMultimapStages(Registry& registry) {
  registry.add(stageInfo<BuildStage>(
      "multimap.build",
      "the paper's Multimap: full resolution in capsules around the path, coarser farther out"));
  registry.add(stageInfo<ExportStage>("export.multimap",
                                      "writes a Multimap as .bt / .ot and its statistics as JSON"));
}

}  // namespace cellmap
