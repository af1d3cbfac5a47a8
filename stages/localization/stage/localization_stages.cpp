#include "stages/localization/stage/localization_stages.hpp"

#include <yaml-cpp/yaml.h>
#include <sstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/process_path_io.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/localization/gicp.hpp"
#include "stages/localization/model.hpp"
#include "stages/localization/scene_prep.hpp"
#include "stages/profiles/profiles_stages.hpp"

namespace cellmap {

nlohmann::json toJson(const Localization& r) {
  const Eigen::Vector3d p = r.T_world_part.translation();
  const Eigen::Vector4d q = quaternionXYZW(r.T_world_part);
  return {{"T_world_part",
           {{"position", {p.x(), p.y(), p.z()}}, {"orientation", {q[0], q[1], q[2], q[3]}}}},
          {"converged", r.converged},
          {"iterations", r.iterations},
          {"fitness", r.fitness},
          {"inlier_rmse_m", r.inlier_rmse_m},
          {"overlap", r.overlap},
          {"seconds", r.seconds}};
}

void writePartPose(const Pose& T_world_part, const std::filesystem::path& file) {
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::BeginMap << YAML::Key << "T_world_part" << YAML::Value;
  emitPose(out, T_world_part);
  out << YAML::EndMap;
  writeTextAtomically(
      file, std::string("# the part's pose found by cellmap localization\n") + out.c_str() + "\n");
}

namespace {

/// The mean viewing direction of each pass (world frame): the sensors' z axes.
std::vector<Eigen::Vector3d> passViewDirections(const SensorCloud& cloud) {
  std::vector<Eigen::Vector3d> sum(cloud.passes.size(), Eigen::Vector3d::Zero());
  for (const auto& info : cloud.profiles) sum[info.pass] += info.T_world_sensor.rotation().col(2);
  std::vector<Eigen::Vector3d> out;
  for (const auto& s : sum)
    if (s.norm() > 1e-9) out.push_back(s.normalized());
  return out;
}

/// localize.icp: the part's pose by point-to-plane ICP of the scan onto the CAD model, from the
/// cell layout's nominal pose; the process path carried into the world.
class LocalizeIcpStage final : public Stage {
 public:
  using Config = LocalizeIcpConfig;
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

  void run(StageContext& ctx) override {
    const auto& dataset = ctx.artifacts().get<Dataset>("dataset");
    const auto& cloud = ctx.artifacts().get<SensorCloud>("cloud");
    const Location at_dataset{dataset.yaml.string(), std::nullopt, "part"};

    // The model.
    std::filesystem::path mesh = config_.mesh;
    double scale = config_.units == "mm" ? 1e-3 : 1.0;
    if (mesh.empty()) {
      if (!dataset.part) throw InputError("the dataset names no part mesh to localize", at_dataset);
      mesh = dataset.part->mesh;
      if (config_.units == "dataset") scale = dataset.part->scale_to_m;
    }
    const TriangleModel model = loadModel(mesh, scale);

    // The start.
    std::filesystem::path nominal = config_.nominal;
    if (nominal.empty()) {
      if (!dataset.part || !dataset.part->nominal_pose)
        throw InputError("the dataset names no nominal part pose; give localize a 'nominal' file",
                         at_dataset);
      nominal = *dataset.part->nominal_pose;
    }
    const Pose T_start = YamlNode::loadFile(nominal)["T_world_part"].asPose();

    std::vector<Eigen::Vector3d> scan;
    scan.reserve(cloud.size());
    for (const auto& p : cloud.points) scan.push_back(p.cast<double>());
    auto& stats = ctx.stats();
    const Localization result =
        localizePart(scan, passViewDirections(cloud), model, T_start, config_, &stats);

    const std::optional<std::string> failure = gateFailure(result, config_);
    PartPose pose{result, T_start, !failure};
    const nlohmann::json result_json = toJson(result);  // items() of a temporary would dangle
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

Localization localizePart(const std::vector<Eigen::Vector3d>& scan,
                          const std::vector<Eigen::Vector3d>& view_directions_world,
                          const TriangleModel& model, const Pose& T_start,
                          const LocalizeIcpConfig& config, nlohmann::json* stats) {
  SamplingOptions sampling = config.sampling;
  if (config.visible_only && !view_directions_world.empty()) {
    std::vector<Eigen::Vector3d> views;
    for (const auto& d : view_directions_world) views.push_back(T_start.rotation().transpose() * d);
    sampling.view_directions = views;
  }
  const SampledModel samples = sampleSurface(model, sampling);
  ScenePrepOptions prep;
  prep.T_world_part = T_start;
  prep.part_box = partBox(model);
  prep.margin_m = config.crop_margin_m;
  prep.remove_plane = config.remove_plane;
  prep.up_axis = Eigen::Vector3d::UnitZ();
  const PreparedScene prepared = prepareScene(scan, prep);
  const std::vector<Eigen::Vector3d>& scene = prepared.points;
  if (scene.size() < 100)
    throw InputError("only " + std::to_string(scene.size()) +
                     " scan points lie within crop_margin of the part at its start pose: is the "
                     "start pose right, and "
                     "did the scan see the part?");
  if (stats) {
    (*stats)["scene_points"] = scene.size();
    (*stats)["scene_points_after_crop"] = prepared.points_after_crop;
    (*stats)["support_plane_points_removed"] = prepared.plane_points_removed;
    (*stats)["model_samples"] = samples.points.size();
  }
  if (config.method == "gicp") {
    GicpOptions gicp;
    gicp.max_correspondence_m = config.icp.max_correspondence_m;
    gicp.max_iterations = config.icp.max_iterations;
    gicp.huber_delta_m = config.icp.huber_delta_m;
    gicp.schedule = config.icp.schedule;
    return alignGicp(scene, samples, T_start, gicp);
  }
  return align(scene, samples, T_start, config.icp);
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
