#pragma once
/// The localize.* stages: find the part in the scan by ICP against its CAD mesh, and carry the
/// process path from the part into the world with the pose found.
#include <nlohmann/json.hpp>

#include "pipeline/artifacts.hpp"
#include "pipeline/config.hpp"
#include "pipeline/registry.hpp"
#include "stages/localization/icp.hpp"
#include "stages/localization/model.hpp"

namespace cellmap {

/// The keys of localize.icp (and of `cellmap localize --config FILE`).
struct LocalizeIcpConfig {
  std::filesystem::path mesh;
  std::string units = "dataset";
  std::filesystem::path nominal;
  SamplingOptions sampling;
  bool visible_only = true;
  double crop_margin_m = 0.05;
  bool remove_plane = true;
  std::string method = "icp";  ///< set by the stage: icp (localize.icp) or gicp (localize.gicp)
  IcpOptions icp;
  std::vector<double> level_voxels{0.008, 0.004, 0.002};
  std::vector<double> level_correspondences{0.04, 0.01, 0.003};
  double min_fitness = 0.5;
  double max_rmse_m = 0.001;
  std::string on_failure = "stop";
  bool transform_path = true;
  std::string pose_file = "part_pose.yaml";
  std::string path_file = "path_world.yaml";

  void visit(FieldVisitor& v) {
    v.path("mesh", mesh, "the part's CAD mesh (STL/PLY/OBJ); empty: the dataset's part mesh");
    v.choice("units", units, {"dataset", "m", "mm"},
             "units of the mesh's vertices; dataset: as the dataset says");
    v.path("nominal", nominal,
           "YAML with the starting T_world_part; empty: the dataset's nominal pose");
    v.length("sample_spacing", sampling.spacing_m, "mean distance between model surface samples",
             Range::positive());
    v.flag("visible_only", visible_only, "sample only the model faces the passes' sensors can see");
    v.length("crop_margin", crop_margin_m,
             "scan points farther than this outside the part's box at the start pose are ignored",
             Range::positive());
    v.lengthList("level_voxels", level_voxels,
                 "coarse to fine: the scan's voxel size per level (0: every point)",
                 Range::nonNegative());
    v.lengthList("level_correspondences", level_correspondences,
                 "coarse to fine: the matching distance per level", Range::positive());
    v.integer("max_iterations", icp.max_iterations, "Gauss-Newton iterations per level at most",
              Range::atLeast(1));
    v.length("inlier_distance", icp.max_correspondence_m,
             "inlier distance for fitness, RMSE and overlap", Range::positive());
    v.number("min_normal_cos", icp.min_normal_cos,
             "a match is rejected when |cos| of its normals' angle is below this",
             Range::closed(0.0, 1.0));
    v.length("huber", icp.huber_delta_m, "width of the Huber kernel on the point-to-plane residual",
             Range::positive());
    v.number("min_fitness", min_fitness, "quality gate: fraction of scan points near the model",
             Range::closed(0.0, 1.0));
    v.length("max_rmse", max_rmse_m, "quality gate: RMSE of the inliers", Range::positive());
    v.choice("on_failure", on_failure, {"stop", "warn"},
             "when the gate fails: stop the pipeline (a wrong pose means a wrong path) or warn");
    v.flag("remove_plane", remove_plane,
           "remove the support plane (horizontal in the world) the part stands on, by RANSAC");
    v.flag("transform_path", transform_path, "carry the process path from the part into the world");
    v.text("pose_file", pose_file, "the found pose, written to the output folder");
    v.text("path_file", path_file, "the world path, written to the output folder");
    icp.schedule.clear();
    for (std::size_t i = 0; i < std::min(level_voxels.size(), level_correspondences.size()); ++i)
      icp.schedule.push_back(IcpLevel{level_voxels[i], level_correspondences[i]});
  }
  void check(ConfigCheck& c) const {
    c.require(level_voxels.size() == level_correspondences.size() && !level_voxels.empty(),
              "level_correspondences",
              "must give one matching distance per level of level_voxels (" +
                  std::to_string(level_voxels.size()) + ")");
    checkOptions(c, sampling);
    checkOptions(c, icp);
  }
};

/// The localization result as an artifact.
struct PartPose {
  Localization result;
  Pose T_world_part_initial = Pose::Identity();
  bool accepted = false;  ///< passed the quality gate
};

template <>
struct ArtifactTraits<PartPose> {
  static constexpr const char* name = "PartPose";
  static std::size_t count(const PartPose&) { return 1; }
};

/// The result for report.json and `cellmap localize --json`.
[[nodiscard]] nlohmann::json toJson(const Localization& result);

/// Writes `T_world_part: {position, orientation}` (DESIGN.md), atomically.
void writePartPose(const Pose& T_world_part, const std::filesystem::path& file);

/// One localization: the scan points within crop_margin of the model's box at T_start, the model
/// sampled (only the faces seen along `view_directions_world`, if visible_only and any are given),
/// ICP from T_start. Throws InputError when too few scan points lie near the part.
[[nodiscard]] Localization localizePart(const std::vector<Eigen::Vector3d>& scan,
                                        const std::vector<Eigen::Vector3d>& view_directions_world,
                                        const TriangleModel& model, const Pose& T_start,
                                        const LocalizeIcpConfig& config,
                                        nlohmann::json* stats = nullptr);

/// Why a result fails the quality gate (not converged, fitness below min_fitness, RMSE above
/// max_rmse), or nothing when it passes.
[[nodiscard]] std::optional<std::string> gateFailure(const Localization& result,
                                                     const LocalizeIcpConfig& config);

void registerLocalizationStages(Registry& registry);

}  // namespace cellmap
