#include "stages/localization/stage/localization_stages.hpp"

#include <yaml-cpp/yaml.h>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/process_path_io.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/localization/gicp.hpp"
#include "stages/localization/model.hpp"
#include "stages/localization/scene_prep.hpp"
#include "stages/profiles/profiles_stages.hpp"

namespace cellmap {

namespace {

nlohmann::json poseJson(const Pose& T) {
  const Eigen::Vector3d p = T.translation();
  const Eigen::Vector4d q = quaternionXYZW(T);
  return {{"position", {p.x(), p.y(), p.z()}}, {"orientation", {q[0], q[1], q[2], q[3]}}};
}

}  // namespace

nlohmann::json toJson(const PartPose& pose) {
  const Localization& r = pose.result;
  nlohmann::json j{{"T_world_part", poseJson(r.T_world_part)},
                   {"T_world_part_initial", poseJson(pose.T_world_part_initial)},
                   {"converged", r.converged},
                   {"iterations", r.iterations},
                   {"fitness", r.fitness},
                   {"inlier_rmse_m", r.inlier_rmse_m},
                   {"overlap", r.overlap},
                   {"seconds", r.seconds},
                   {"initial", pose.global ? "global" : "nominal"},
                   {"ambiguous", pose.global && pose.global->ambiguous}};
  if (pose.global) {
    nlohmann::json hypotheses = nlohmann::json::array();
    for (const Hypothesis& h : pose.global->hypotheses)
      hypotheses.push_back({{"T_world_part", poseJson(h.T_world_part)},
                            {"fitness", h.fitness},
                            {"coverage", h.coverage},
                            {"score", h.score}});
    for (std::size_t i = 0; i < pose.global->hypotheses.size(); ++i)
      if (const Hypothesis& h = pose.global->hypotheses[i]; h.fine_fitness && h.fine_inliers) {
        hypotheses[i]["fine_fitness"] = *h.fine_fitness;
        hypotheses[i]["fine_inliers"] = *h.fine_inliers;
      }
    j["global"] = {{"fitness", pose.global->fitness},
                   {"coverage", pose.global->coverage},
                   {"segments", pose.global->segments},
                   {"seconds", pose.global->seconds},
                   {"hypotheses", hypotheses}};
  }
  return j;
}

void writePartPose(const Pose& T_world_part, const std::filesystem::path& file,
                   const std::string& units) {
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  const double scale = units == "mm" ? 1e-3 : 1.0;
  out << YAML::BeginMap << YAML::Key << "units" << YAML::Value << (units == "mm" ? "mm" : "m")
      << YAML::Key << "T_world_part" << YAML::Value;
  emitPose(out, T_world_part, scale);
  out << YAML::EndMap;
  writeTextAtomically(
      file, std::string("# the part's pose found by cellmap localization\n") + out.c_str() + "\n");
}

namespace {

/// The sensors' viewing directions (world frame, their z axes), one per 10 degrees of direction
/// seen: a circle around the part looks at it from every side, so one mean per pass would not do.
std::vector<Eigen::Vector3d> viewDirections(const SensorCloud& cloud) {
  const double same = std::cos(10.0 * M_PI / 180.0);
  std::vector<Eigen::Vector3d> out;
  for (const auto& info : cloud.profiles) {
    const Eigen::Vector3d d = info.T_world_sensor.rotation().col(2).normalized();
    if (std::none_of(out.begin(), out.end(),
                     [&](const Eigen::Vector3d& o) { return o.dot(d) >= same; }))
      out.push_back(d);
  }
  return out;
}

/// localize.icp: the part's pose by point-to-plane ICP of the scan onto the CAD model, from the
/// cell layout's nominal pose; the process path carried into the world.
class LocalizeIcpStage final : public Stage {
 public:
  using Config = LocalizeIcpConfig;
  /// The files it reads: the config's, else the dataset's part.
  struct Files {
    std::filesystem::path mesh;
    double scale = 1.0;  ///< mesh units to m
    std::filesystem::path nominal;
  };
  [[nodiscard]] Files filesOf(const Dataset& dataset) const {
    const Location at_dataset{dataset.yaml.string(), std::nullopt, "part"};
    Files f;
    f.mesh = config_.mesh;
    f.scale = config_.units == "mm" ? 1e-3 : 1.0;
    if (f.mesh.empty()) {
      if (!dataset.part) throw InputError("the dataset names no part mesh to localize", at_dataset);
      f.mesh = dataset.part->mesh;
      if (config_.units == "dataset") f.scale = dataset.part->scale_to_m;
    }
    f.nominal = config_.nominal;
    if (f.nominal.empty() && dataset.part && dataset.part->nominal_pose)
      f.nominal = *dataset.part->nominal_pose;
    if (f.nominal.empty() && config_.initial == "nominal")
      throw InputError(
          "the dataset names no nominal part pose; give localize a 'nominal' file, or "
          "initial: global",
          at_dataset);
    return f;
  }
  explicit LocalizeIcpStage(Config config) : config_(std::move(config)) {}

  std::vector<Port> inputs() const override {
    std::vector<Port> in{port<SensorCloud>("cloud"), port<Dataset>("dataset")};
    if (config_.transform_path) in.push_back(port<ProcessPath>("path"));
    return in;
  }
  std::vector<Port> outputs() const override {
    std::vector<Port> out{port<PartPose>("part_pose")};
    if (config_.transform_path) out.push_back(port<ProcessPath>("path"));
    return out;
  }

  /// The mesh and nominal pose the dataset must name when the config gives none.
  void preflight(PreflightContext& ctx) const override {
    if (ctx.known().has("dataset")) (void)filesOf(ctx.known().get<Dataset>("dataset"));
  }

  void run(StageContext& ctx) override {
    const auto& dataset = ctx.artifacts().get<Dataset>("dataset");
    const auto& cloud = ctx.artifacts().get<SensorCloud>("cloud");

    // The model, and the nominal pose: the start, or with initial: global what picks among equal
    // fits.
    const Files files = filesOf(dataset);
    const TriangleModel model = loadModel(files.mesh, files.scale);
    const std::filesystem::path& nominal_file = files.nominal;
    std::optional<Pose> nominal;
    if (!nominal_file.empty()) nominal = readPartPose(nominal_file);

    LocalizationScan scan;
    scan.points.reserve(cloud.size());
    for (const auto& p : cloud.points) scan.points.push_back(p.cast<double>());
    if (config_.initial == "global" && cloud.hasOrigins()) {  // only the global search uses them
      scan.origins.reserve(cloud.size());
      for (std::size_t i = 0; i < cloud.size(); ++i) scan.origins.push_back(cloud.origin(i));
    }
    // A world cloud without sensor poses says nothing about which way its sensor looked.
    if (cloud.origins == RayOrigins::SensorPoses) scan.view_directions = viewDirections(cloud);
    auto& stats = ctx.stats();
    PartPose pose = localizePart(scan, model, nominal, config_, &stats, ctx.progressCallback());
    const Localization& result = pose.result;
    const Pose& T_start = pose.T_world_part_initial;

    const std::optional<std::string> failure = gateFailure(result, config_);
    pose.accepted = !failure;
    const nlohmann::json result_json = toJson(pose);  // items() of a temporary would dangle
    for (const auto& [k, v] : result_json.items()) stats[k] = v;
    stats["start_offset_m"] = translationDistance(T_start, result.T_world_part);
    stats["start_offset_deg"] = rotationAngle(T_start, result.T_world_part) * 180.0 / M_PI;
    stats["accepted"] = pose.accepted;
    if (dataset.ground_truth) {
      const Pose truth = YamlNode::loadFile(*dataset.ground_truth)["T_world_part"].asPose();
      stats["error_vs_ground_truth_m"] = translationDistance(truth, result.T_world_part);
      stats["error_vs_ground_truth_deg"] = rotationAngle(truth, result.T_world_part) * 180.0 / M_PI;
    }
    if (failure) {
      const std::string why = *failure;
      if (config_.on_failure == "stop")
        throw InputError(why +
                         "; a wrong pose means a wrong path (on_failure: warn goes on anyway)");
      ctx.warn(why + "; going on because on_failure is warn");
    }

    writePartPose(result.T_world_part, ctx.output(config_.pose_file));
    if (config_.transform_path) {
      ProcessPath path = ctx.artifacts().get<ProcessPath>("path");
      if (path.frame == ProcessPath::Frame::Part) path = path.transformed(result.T_world_part);
      writeProcessPath(path, ctx.output(config_.path_file));
      ctx.artifacts().put("path", std::move(path));
    }
    ctx.artifacts().put("part_pose", std::move(pose));
  }

 private:
  Config config_;
};

/// localize.gicp: the same stage with Generalized-ICP (plane-to-plane) as the fine alignment.
class LocalizeGicpStage final : public Stage {
 public:
  using Config = LocalizeIcpConfig;
  explicit LocalizeGicpStage(Config config) : inner_(withGicp(std::move(config))) {}
  std::vector<Port> inputs() const override { return inner_.inputs(); }
  std::vector<Port> outputs() const override { return inner_.outputs(); }
  void run(StageContext& ctx) override { inner_.run(ctx); }

 private:
  static Config withGicp(Config c) {
    c.method = "gicp";
    return c;
  }
  LocalizeIcpStage inner_;
};

/// The model's samples, or an InputError naming the mesh where there are none: ICP has nothing
/// to align to.
SampledModel samplesOf(const TriangleModel& model, const SamplingOptions& sampling) {
  SampledModel samples = sampleSurface(model, sampling);
  if (!samples.points.empty()) return samples;
  std::ostringstream why;
  if (samples.area_m2 > 0.0)
    why << (sampling.view_directions ? "the faces of the mesh seen from the start pose ("
                                     : "the mesh (")
        << samples.area_m2 << " m^2) hold no sample at " << sampling.spacing_key << " "
        << sampling.spacing_m * 1e3 << " mm: lower it, or check the mesh's units";
  else
    why << "no face of the mesh is seen from the sensors at the start pose (visible_only): "
           "nothing to align the scan to";
  throw InputError(why.str(), Location{model.file, std::nullopt, {}});
}

}  // namespace

std::optional<std::string> gateFailure(const Localization& r, const LocalizeIcpConfig& config) {
  if (r.converged && r.fitness >= config.min_fitness && r.inlier_rmse_m <= config.max_rmse_m)
    return std::nullopt;
  std::ostringstream why;
  why << "the part was not found reliably: converged " << (r.converged ? "yes" : "no")
      << ", fitness " << r.fitness << " (min_fitness " << config.min_fitness << "), inlier RMSE "
      << r.inlier_rmse_m * 1e3 << " mm (max_rmse " << config.max_rmse_m * 1e3 << " mm)";
  return why.str();
}

PartPose localizePart(const LocalizationScan& scan, const TriangleModel& mesh,
                      const std::optional<Pose>& nominal, const LocalizeIcpConfig& config,
                      nlohmann::json* stats, const ProgressCallback& progress) {
  PartPose pose;
  OpeningFill fill;
  const TriangleModel model =
      config.fill_openings ? fillOpenings(mesh, 2.0 * config.sampling.spacing_m, &fill) : mesh;
  if (stats && config.fill_openings) {
    (*stats)["model_open_edges"] = fill.open_edges;
    (*stats)["model_fill_area_m2"] = fill.added_area_m2;
  }
  // With initial: global, the support plane found on the whole search region.
  std::optional<Eigen::Vector4d> support_plane;
  if (config.initial == "global") {
    // No prior: the scan (in the search box) without its support plane, against samples of every
    // face.
    std::vector<Eigen::Vector3d> points, origins;
    if (config.global_search_box.size() == 6) {
      const auto& b = config.global_search_box;
      const Eigen::AlignedBox3d box(Eigen::Vector3d(b[0], b[1], b[2]),
                                    Eigen::Vector3d(b[3], b[4], b[5]));
      for (std::size_t i = 0; i < scan.points.size(); ++i)
        if (box.contains(scan.points[i])) {
          points.push_back(scan.points[i]);
          if (!scan.origins.empty()) origins.push_back(scan.origins[i]);
        }
      if (points.empty()) throw InputError("no scan point lies inside global_search_box");
    }
    const bool cropped = config.global_search_box.size() == 6;
    ScenePrepOptions prep;
    prep.remove_plane = config.remove_plane;
    prep.up_axis = Eigen::Vector3d::UnitZ();
    prep.plane_distance_m = config.plane_distance_m;
    prep.plane_max_angle_rad = config.plane_max_angle_rad;
    const PreparedScene prepared =
        prepareScene(cropped ? points : scan.points, prep, cropped ? origins : scan.origins);
    SamplingOptions sampling = config.sampling;
    if (config.global.voxel_m / 4.0 < sampling.spacing_m) {
      sampling.spacing_m = config.global.voxel_m / 4.0;
      sampling.spacing_key = "global_voxel (its quarter samples the model)";
    }
    GlobalOptions global = config.global;
    global.scene_viewpoint = scan.viewpoint;
    global.method =
        config.global_method == "segments" ? GlobalMethod::Segments : GlobalMethod::Features;
    global.support_plane = prepared.plane;
    support_plane = prepared.plane;
    pose.global = alignGlobal(prepared.points, samplesOf(model, sampling), global, nominal,
                              prepared.origins, progress);
    if (stats) {
      (*stats)["global_scene_points"] = prepared.points.size();
      (*stats)["global_support_plane_points_removed"] = prepared.plane_points_removed;
    }
    if (!pose.global->found && global.method == GlobalMethod::Segments)
      throw InputError("the global search found no pose of the part in the scan (" +
                       std::to_string(pose.global->segments) +
                       " segments of the part's size tried, none fitted to "
                       "global_inlier_fraction " +
                       std::to_string(config.global.inlier_fraction) +
                       "): did the scan see the part, and are global_segment_tolerance and "
                       "global_voxel right for the scan's point spacing?");
    if (!pose.global->found)
      throw InputError(
          "the global search found no pose of the part in the scan (no " +
          std::to_string(config.global.runs) +
          " sample-consensus run reached global_inlier_fraction " +
          std::to_string(config.global.inlier_fraction) +
          "): did the scan see the part, and are global_voxel and the radii right for its size?");
    pose.T_world_part_initial = pose.global->T_world_part;
  } else {
    if (!nominal) throw InputError("initial: nominal needs a nominal pose");
    pose.T_world_part_initial = *nominal;
  }

  // The fine stage from a start pose: the model's faces seen from there sampled, the scan cropped
  // around the part, ICP (not run when fewer than 100 scan points lie in the crop).
  struct FineRun {
    std::optional<Localization> result;
    PreparedScene prepared;
    std::size_t samples = 0;
  };
  // After the global search the part is already about as close as its inlier distance: the
  // coarse levels, made for starts centimetres off, would only blur thin walls.
  IcpOptions icp = config.icp;
  if (pose.global) {
    const double near = 2.0 * config.global.inlier_distance_m;
    while (icp.schedule.size() > 1 && icp.schedule.front().max_correspondence_m > near)
      icp.schedule.erase(icp.schedule.begin());
  }
  const auto fine = [&](const Pose& T_start) {
    SamplingOptions sampling = config.sampling;
    if (config.visible_only && !scan.view_directions.empty()) {
      std::vector<Eigen::Vector3d> views;
      for (const auto& d : scan.view_directions)
        views.push_back(T_start.rotation().transpose() * d);
      sampling.view_directions = views;
    }
    const SampledModel samples = samplesOf(model, sampling);
    ScenePrepOptions prep;
    prep.T_world_part = T_start;
    prep.part_box = partBox(model);
    prep.margin_m = config.crop_margin_m;
    prep.remove_plane = config.remove_plane;
    prep.up_axis = Eigen::Vector3d::UnitZ();
    prep.plane_distance_m = config.plane_distance_m;
    prep.plane_max_angle_rad = config.plane_max_angle_rad;
    // The same plane again: fitted anew in the crop, it could be a large flat face of the part.
    prep.known_plane = support_plane;
    // Without one, the lowest of the crop's large horizontal planes, for the same reason.
    prep.plane_candidates = 3;
    FineRun run{std::nullopt, prepareScene(scan.points, prep), samples.points.size()};
    if (run.prepared.points.size() < 100) return run;
    if (config.method == "gicp") {
      GicpOptions gicp;
      gicp.max_correspondence_m = icp.max_correspondence_m;
      gicp.max_iterations = icp.max_iterations;
      gicp.huber_delta_m = icp.huber_delta_m;
      gicp.convergence_translation_m = icp.convergence_translation_m;
      gicp.convergence_rotation_rad = icp.convergence_rotation_rad;
      gicp.schedule = icp.schedule;
      run.result = alignGicp(run.prepared.points, samples, T_start, gicp, progress);
    } else {
      run.result = align(run.prepared.points, samples, T_start, icp, progress);
    }
    return run;
  };

  FineRun run;
  if (pose.global && pose.global->ambiguous) {
    // The search's scores are close: refine each near-best pose and choose by the scan points
    // the fine stage explains, which tells apart what the coarse voxels could not (a part lying
    // on one end or the other). Each run crops around its own pose, so the count, not the
    // fraction of its crop, is what compares.
    GlobalResult& g = *pose.global;
    const double bar = (1.0 - config.global.ambiguity_tolerance) * g.hypotheses.front().score;
    std::vector<double> inliers;
    std::vector<Pose> starts;
    std::vector<FineRun> runs;
    for (Hypothesis& h : g.hypotheses) {
      if (h.score < bar) break;
      runs.push_back(fine(h.T_world_part));
      const FineRun& r = runs.back();
      if (r.result) {
        h.fine_fitness = r.result->fitness;
        h.fine_inliers = static_cast<std::size_t>(
            std::llround(r.result->fitness * static_cast<double>(r.prepared.points.size())));
      }
      inliers.push_back(h.fine_inliers ? static_cast<double>(*h.fine_inliers) : 0.0);
      starts.push_back(h.T_world_part);
    }
    const std::size_t chosen = chooseNearBest(inliers, starts, config.global, nominal, g.ambiguous);
    const Hypothesis& h = g.hypotheses[chosen];
    g.T_world_part = h.T_world_part;
    g.fitness = h.fitness;
    g.coverage = h.coverage;
    pose.T_world_part_initial = h.T_world_part;
    run = std::move(runs[chosen]);
  } else {
    run = fine(pose.T_world_part_initial);
  }
  if (!run.result)
    throw InputError("only " + std::to_string(run.prepared.points.size()) +
                     " scan points lie within crop_margin of the part at its start pose: is the "
                     "start pose right, and did the scan see the part?");
  if (stats) {
    (*stats)["scene_points"] = run.prepared.points.size();
    (*stats)["scene_points_after_crop"] = run.prepared.points_after_crop;
    (*stats)["support_plane_points_removed"] = run.prepared.plane_points_removed;
    (*stats)["model_samples"] = run.samples;
  }
  pose.result = *run.result;
  return pose;
}

void registerLocalizationStages(Registry& registry) {
  registry.add(stageInfo<LocalizeGicpStage>(
      "localize.gicp",
      "the part's pose by Generalized-ICP against its CAD mesh; the path carried into the world"));
  registry.add(stageInfo<LocalizeIcpStage>("localize.icp",
                                           "the part's pose by point-to-plane ICP against its CAD "
                                           "mesh; the path carried into the world"));
}

}  // namespace cellmap
