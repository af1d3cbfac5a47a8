#pragma once
/// The localize.* stages: find the part in the scan by ICP against its CAD mesh, and carry the
/// process path from the part into the world with the pose found.
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "pipeline/artifacts.hpp"
#include "pipeline/config.hpp"
#include "pipeline/registry.hpp"
#include "stages/localization/global.hpp"
#include "stages/localization/icp.hpp"
#include "stages/localization/model.hpp"

namespace cellmap {

/// The keys of localize.icp (and of `cellmap localize --config FILE`).
struct LocalizeIcpConfig {
  std::filesystem::path mesh;
  std::string units = "dataset";
  std::filesystem::path nominal;
  std::string initial = "nominal";
  GlobalOptions global = defaultGlobal();
  std::string global_method = "features";
  std::vector<double> global_search_box;
  SamplingOptions sampling;
  bool visible_only = true;
  bool fill_openings = false;
  double crop_margin_m = 0.05;
  bool remove_plane = true;
  double plane_distance_m = 0.002;
  double plane_max_angle_rad = 10.0 * M_PI / 180.0;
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
    v.inputFile("mesh", mesh, "the part's CAD mesh (STL/PLY/OBJ); empty: the dataset's part mesh");
    v.choice("units", units, {"dataset", "m", "mm"},
             "units of the mesh's vertices; dataset: as the dataset says");
    v.inputFile("nominal", nominal,
                "YAML with the nominal T_world_part; empty: the dataset's nominal pose");
    v.choice("initial", initial, {"nominal", "global"},
             "where ICP starts: the nominal pose, or a global search of the whole scan by FPFH "
             "features and sample consensus (no prior; the nominal pose, if any, only picks among "
             "equally good fits of a symmetric part)");
    v.choice("global_method", global_method, {"features", "segments"},
             "initial: global - where the candidate poses come from: FPFH features and sample "
             "consensus (dense scans), or segments: each connected piece of the scan of the part's "
             "size, the model's principal axes put on the piece's (sparse scans, parts standing "
             "apart once the support plane is removed)");
    v.length("global_segment_tolerance", global.segment_tolerance_m,
             "global_method: segments - scan points nearer than this are one piece",
             Range::positive());
    v.integer("global_min_segment_points", global.min_segment_points,
              "global_method: segments - pieces with fewer points (after the voxel average) are "
              "not tried",
              Range::atLeast(3));
    v.lengthList("global_search_box", global_search_box,
                 "initial: global - search only the scan inside this world box, [x_min, y_min, "
                 "z_min, x_max, y_max, z_max] (e.g. the space above the pallet); empty: all of it");
    v.length("global_voxel", global.voxel_m,
             "initial: global - the voxel both clouds are averaged to for the features",
             Range::positive());
    v.length("global_keypoint_voxel", global.keypoint_voxel_m,
             "initial: global - one model feature per voxel of this size (0: every voxel)",
             Range::nonNegative());
    v.number("global_keypoint_fraction", global.keypoint_fraction,
             "initial: global - only the most curved this fraction of the model's points (edges, "
             "corners) are keypoints",
             Range::closed(0.0, 1.0));
    v.length("global_normal_radius", global.normal_radius_m,
             "initial: global - the neighbourhood of the normals", Range::positive());
    v.length("global_feature_radius", global.feature_radius_m,
             "initial: global - the neighbourhood of the FPFH features", Range::positive());
    v.length("global_inlier_distance", global.inlier_distance_m,
             "initial: global - a model point this near a scan point is an inlier",
             Range::positive());
    v.number("global_inlier_fraction", global.inlier_fraction,
             "initial: global - fraction of the model's features that must be inliers of a pose",
             Range::closed(0.0, 1.0));
    v.integer("global_runs", global.runs,
              "initial: global - independent sample-consensus runs (distinct fits are compared)",
              Range::atLeast(1));
    v.integer("global_iterations", global.max_iterations,
              "initial: global - sample-consensus iterations per run", Range::atLeast(1));
    v.number("global_ambiguity_tolerance", global.ambiguity_tolerance,
             "initial: global - a distinct fit within this fraction of the best makes the result "
             "ambiguous",
             Range::closed(0.0, 1.0));
    v.length("sample_spacing", sampling.spacing_m, "mean distance between model surface samples",
             Range::positive());
    v.flag("visible_only", visible_only, "sample only the model faces the passes' sensors can see");
    v.flag("fill_openings", fill_openings,
           "close an open mesh (e.g. a CAD export of the front faces only) with the pieces of its "
           "convex hull through which one sees the mesh's inside, so that a side of the part the "
           "mesh lacks is matched too");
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
    v.length("convergence_translation", icp.convergence_translation_m,
             "a level has converged when an update moves the part by less than this ...",
             Range::positive());
    v.angle("convergence_rotation", icp.convergence_rotation_rad,
            "... and turns it by less than this", Range::positive());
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
    v.length("plane_distance", plane_distance_m,
             "scan points this near the support plane are removed with it", Range::positive());
    v.angle("plane_max_angle", plane_max_angle_rad,
            "the support plane's normal is at most this far from the world's z axis",
            Range::closed(0.0, M_PI / 2.0));
    v.flag("transform_path", transform_path, "carry the process path from the part into the world");
    v.text("pose_file", pose_file, "the found pose, written to the output folder");
    v.text("path_file", path_file, "the world path, written to the output folder");
    icp.schedule.clear();
    for (std::size_t i = 0; i < std::min(level_voxels.size(), level_correspondences.size()); ++i)
      icp.schedule.push_back(IcpLevel{level_voxels[i], level_correspondences[i]});
  }
  /// The config key of an IcpOptions member that validate() names.
  static std::string icpKey(const std::string& key) {
    if (key.find(".voxel_m") != std::string::npos) return "level_voxels";
    if (key.rfind("icp.schedule", 0) == 0) return "level_correspondences";
    if (key == "icp.max_correspondence_m") return "inlier_distance";
    if (key == "icp.huber_delta_m") return "huber";
    return key.rfind("icp.", 0) == 0 ? key.substr(4) : key;
  }
  /// The config key of a GlobalOptions member that validate() names ("global.voxel" ->
  /// "global_voxel").
  static std::string globalKey(const std::string& key) {
    if (key == "global.max_iterations") return "global_iterations";
    return key.rfind("global.", 0) == 0 ? "global_" + key.substr(7) : key;
  }
  /// The global search's defaults for parts of a few hundred millimetres scanned at about 1 mm.
  static GlobalOptions defaultGlobal() {
    GlobalOptions g;
    g.voxel_m = 0.008;
    g.keypoint_voxel_m = 0.016;
    g.keypoint_fraction = 0.3;
    g.normal_radius_m = 0.02;
    g.feature_radius_m = 0.04;
    g.inlier_distance_m = 0.008;
    g.runs = 4;
    g.max_iterations = 5000;
    return g;
  }
  void check(ConfigCheck& c) const {
    c.require(level_voxels.size() == level_correspondences.size() && !level_voxels.empty(),
              "level_correspondences",
              "must give one matching distance per level of level_voxels (" +
                  std::to_string(level_voxels.size()) + ")");
    c.require(global_search_box.empty() ||
                  (global_search_box.size() == 6 && global_search_box[0] < global_search_box[3] &&
                   global_search_box[1] < global_search_box[4] &&
                   global_search_box[2] < global_search_box[5]),
              "global_search_box",
              "must be empty or [x_min, y_min, z_min, x_max, y_max, z_max] with each min < max");
    checkOptions(c, sampling);
    checkOptions(c, icp, icpKey);
    checkOptions(c, global, globalKey);
  }
};

/// The localization result as an artifact.
struct PartPose {
  Localization result;                           ///< the fine alignment
  Pose T_world_part_initial = Pose::Identity();  ///< where it started
  std::optional<GlobalResult> global;            ///< the global search, with initial: global
  bool accepted = false;                         ///< passed the quality gate
};

template <>
struct ArtifactTraits<PartPose> {
  static constexpr const char* name = "PartPose";
  static std::size_t count(const PartPose&) { return 1; }
};

/// The result for report.json and `cellmap localize --json`: the fine alignment's values, where it
/// started, and with initial: global the search's fitness, hypotheses and ambiguity.
[[nodiscard]] nlohmann::json toJson(const PartPose& pose);

/// Writes `units` and `T_world_part: {position, orientation}` (DESIGN.md), the position in
/// `units` (m or mm), atomically.
void writePartPose(const Pose& T_world_part, const std::filesystem::path& file,
                   const std::string& units = "m");

/// The scan a part is localized in (world frame, m).
struct LocalizationScan {
  std::vector<Eigen::Vector3d> points;
  /// Per point its sensor origin, or empty. The global search turns normals towards them.
  std::vector<Eigen::Vector3d> origins;
  /// Where the global search turns normals to when there are no origins.
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  /// The sensors' viewing directions, for sampling only the faces they can see; may be empty.
  std::vector<Eigen::Vector3d> view_directions;
};

/// One localization. With initial: nominal, ICP starts at `nominal` (required). With initial:
/// global, the whole scan (support plane removed) is searched first, and `nominal`, if given, picks
/// among equally good fits. Then: the scan points within crop_margin of the model's box at the
/// start without the support plane (with initial: global the one the search removed, not one
/// fitted anew in the crop), the model sampled (only the faces seen along the view directions, if
/// visible_only), ICP.
/// Throws InputError when too few scan points lie near the part, or the search finds no pose.
/// `accepted` is left false: see gateFailure(). `progress` counts the fine alignment's iterations.
[[nodiscard]] PartPose localizePart(const LocalizationScan& scan, const TriangleModel& model,
                                    const std::optional<Pose>& nominal,
                                    const LocalizeIcpConfig& config,
                                    nlohmann::json* stats = nullptr,
                                    const ProgressCallback& progress = {});

/// Why a result fails the quality gate (not converged, fitness below min_fitness, RMSE above
/// max_rmse), or nothing when it passes.
[[nodiscard]] std::optional<std::string> gateFailure(const Localization& result,
                                                     const LocalizeIcpConfig& config);

void registerLocalizationStages(Registry& registry);

}  // namespace cellmap
