#include "stages/profiles/profiles_stages.hpp"

#include "pipeline/core/plausibility.hpp"
#include "pipeline/process_path_io.hpp"
#include "stages/profiles/load.hpp"

namespace cellmap {
namespace {

/// The config's dataset description; a ConfigError if the config names none.
Dataset readConfigDataset(const std::filesystem::path& folder) {
  if (folder.empty())
    throw ConfigError(
        "profiles.load reads the config's dataset, and the config names none: add "
        "'dataset: <folder>' at the top of the config or --set dataset=<folder>");
  return readDataset(folder);
}

/// profiles.load: reads every pass of the config's dataset, puts each profile at its sensor pose.
class LoadStage final : public Stage {
 public:
  struct Config {
    LoadOptions options;
    std::vector<double> range_m;
    std::string implausible_rays = "refuse";
    void visit(FieldVisitor& v) {
      v.textList("passes", options.passes, "the passes to load, in order; empty: every pass");
      v.flag("keep_intensity", options.keep_intensity, "keep the PCD's intensity field");
      v.lengthList("range", range_m,
                   "[min, max]: the distance from its sensor a valid point can lie at; empty: "
                   "the dataset's sensor.range, else [10 mm, 10 m]",
                   Range::nonNegative());
      v.choice("implausible_rays", implausible_rays, {"refuse", "drop", "keep"},
               "points behind their sensor or outside the range: refuse the dataset, or drop "
               "or keep them with a warning (keep: for map.endpoints, which casts no rays)");
    }
    void check(ConfigCheck& c) const {
      c.require(range_m.empty() || (range_m.size() == 2 && range_m[0] < range_m[1]), "range",
                "expected [min, max] with min < max, e.g. [50 mm, 450 mm]");
    }
  };
  explicit LoadStage(Config config) : config_(std::move(config)) {}

  std::vector<Port> inputs() const override { return {}; }
  std::vector<Port> outputs() const override {
    return {port<Dataset>("dataset"), port<SensorCloud>("cloud")};
  }

  /// dataset.yaml read and every file it names opened (readDataset); the passes it selects.
  void preflight(PreflightContext& ctx) const override {
    Dataset dataset = readConfigDataset(ctx.dataset());
    ctx.known().put("cloud", expectedCloud(dataset, config_.options));
    ctx.known().put("dataset", std::move(dataset));
  }

  void run(StageContext& ctx) override {
    Dataset dataset = readConfigDataset(ctx.dataset());
    LoadOptions options = config_.options;
    if (!config_.range_m.empty())
      options.range = RangeWindow{config_.range_m[0], config_.range_m[1]};
    options.implausible_rays = config_.implausible_rays == "drop"   ? ImplausibleRays::Drop
                               : config_.implausible_rays == "keep" ? ImplausibleRays::Keep
                                                                    : ImplausibleRays::Refuse;
    LoadResult result = loadDataset(dataset, options, [&ctx](std::size_t done, std::size_t total) {
      ctx.progress(done, total, "profiles");
    });
    auto& stats = ctx.stats();
    stats["dataset"] = dataset.name;
    stats["profiles"] = result.stats.profiles;
    stats["points_read"] = result.stats.points_read;
    stats["points_kept"] = result.stats.points_kept;
    stats["points_dropped_no_return"] = result.stats.points_dropped;
    stats["range_m"] = {result.stats.range.min_m, result.stats.range.max_m};
    stats["range_from"] = result.stats.range_from;
    stats["points_behind_sensor"] = result.stats.points_behind;
    stats["points_outside_range"] = result.stats.points_outside_range;
    stats["ray_origins"] = rayOriginsName(result.cloud.origins);
    for (const auto& p : result.stats.passes) {
      stats["passes"].push_back({{"name", p.name},
                                 {"profiles", p.profiles},
                                 {"points_read", p.points_read},
                                 {"points_kept", p.points_kept},
                                 {"points_dropped_no_return", p.points_dropped},
                                 {"points_behind_sensor", p.points_behind},
                                 {"points_outside_range", p.points_outside_range},
                                 {"empty_profiles", p.empty_profiles},
                                 {"seconds", p.seconds}});
      if (p.points_behind + p.points_outside_range > 0)
        ctx.warn("pass " + p.name + ": " + std::to_string(p.points_behind) +
                 " points behind their sensor and " + std::to_string(p.points_outside_range) +
                 " outside its range were " +
                 (options.implausible_rays == ImplausibleRays::Drop ? "dropped" : "kept") +
                 " (implausible_rays: " + config_.implausible_rays + ")");
      if (p.empty_profiles == p.profiles && p.profiles > 0)
        ctx.warn("pass " + p.name + " has no valid point in any of its " +
                 std::to_string(p.profiles) + " profiles");
    }
    if (const auto w = implausibleExtent(largestExtent(result.cloud.points), "the dataset's cloud",
                                         "If so, declare sensor.units: mm in dataset.yaml (or "
                                         "import with --units mm)."))
      ctx.warn(*w);
    if (!result.cloud.hasOrigins())
      ctx.warn(
          "the cloud has no sensor origins (a world cloud imported without them): only "
          "stages that cast no rays run on it (map.endpoints, not map.octomap)");
    if (result.cloud.empty())
      throw InputError("the dataset holds no valid point (every return is NaN)",
                       Location{dataset.yaml.string(), std::nullopt, {}});
    ctx.artifacts().put("dataset", std::move(dataset));
    ctx.artifacts().put("cloud", std::move(result.cloud));
  }

 private:
  Config config_;
};

/// The dataset's process_path, or an InputError saying how to give one.
std::filesystem::path datasetPath(const Dataset& dataset) {
  if (!dataset.process_path)
    throw InputError(
        "the dataset names no process_path; add one there or give profiles.path a file",
        Location{dataset.yaml.string(), std::nullopt, "process_path"});
  return *dataset.process_path;
}

/// profiles.path: the process path, from a file or the dataset's process_path.
class PathStage final : public Stage {
 public:
  struct Config {
    std::filesystem::path file;
    void visit(FieldVisitor& v) {
      v.inputFile("file", file,
                  "a process path YAML (datasets/README.md); empty: the dataset's process_path");
    }
  };
  explicit PathStage(Config config) : config_(std::move(config)) {}

  std::vector<Port> inputs() const override {
    if (config_.file.empty()) return {port<Dataset>("dataset")};
    return {};
  }
  std::vector<Port> outputs() const override { return {port<ProcessPath>("path")}; }

  /// Without a file of its own, the dataset must name a process path.
  void preflight(PreflightContext& ctx) const override {
    if (config_.file.empty() && ctx.known().has("dataset"))
      (void)datasetPath(ctx.known().get<Dataset>("dataset"));
  }

  void run(StageContext& ctx) override {
    const std::filesystem::path file =
        config_.file.empty() ? datasetPath(ctx.artifacts().get<Dataset>("dataset")) : config_.file;
    ProcessPath path = readProcessPath(file);
    ctx.stats()["file"] = file.string();
    ctx.stats()["frame"] = frameName(path.frame);
    ctx.stats()["waypoints"] = path.waypoints.size();
    ctx.artifacts().put("path", std::move(path));
  }

 private:
  Config config_;
};

}  // namespace

void registerProfilesStages(Registry& registry) {
  registry.add(stageInfo<PathStage>("profiles.path",
                                    "reads a process path (part or world frame) for the Multimap"));
  registry.add(stageInfo<LoadStage>(
      "profiles.load",
      "a dataset's passes -> one world-frame cloud; each point keeps its pass and sensor origin"));
}

}  // namespace cellmap
