#pragma once
/// Registration between passes: every pass of a SensorCloud is aligned rigidly to a reference
/// (the first pass, or the union of the passes aligned before it), and the correction moves the
/// pass's points and its sensor poses alike, so every point keeps its ray. The robot's pose error
/// of a pass is taken as one rigid motion of the world (a per-pass offset).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/core/geometry.hpp"
#include "pipeline/core/progress_callback.hpp"
#include "pipeline/core/sensor_cloud.hpp"

namespace cellmap {

/// How a pass is aligned to its reference.
enum class RegistrationMethod {
  Icp,   ///< point-to-plane ICP (cellmap::align, stages/localization)
  Gicp,  ///< Generalized-ICP, plane-to-plane (cellmap::alignGicp, stages/localization)
  Ndt,   ///< pcl::NormalDistributionsTransform
};

/// What a pass is aligned to.
enum class RegistrationReference {
  First,       ///< every pass to the first pass (the first that has points)
  Sequential,  ///< each pass to the union of the passes accepted before it, in order
};

struct RegistrationOptions {
  RegistrationMethod method = RegistrationMethod::Icp;
  RegistrationReference reference = RegistrationReference::First;
  /// Both clouds are averaged to voxels of this edge (m) before aligning; 0 uses every point.
  double voxel_m = 0.002;
  /// ICP/GICP: matches farther apart than this (m) are rejected on the first level ...
  double max_correspondence_m = 0.01;
  /// ... and farther than this (m) on the second, fine level (<= max_correspondence_m).
  double final_correspondence_m = 0.002;
  /// Iterations at most (per level for ICP/GICP).
  int max_iterations = 30;
  /// Converged when an update moves the pass by less than this (m) ...
  double convergence_translation_m = 1e-6;
  /// ... and rotates it by less than this (rad).
  double convergence_rotation_rad = 1e-6;
  /// NDT: edge of the target's normal-distribution cells (m).
  double ndt_resolution_m = 0.02;
  /// NDT: largest step of the More-Thuente line search (m).
  double ndt_step_size_m = 0.005;
  /// Inlier distance (m) for the quality metrics: fitness, inlier RMSE, overlap.
  double inlier_distance_m = 0.003;
  /// Quality gate: a pass is corrected only if the method converged, at least this fraction of
  /// its points lie within inlier_distance_m of the reference ...
  double min_fitness = 0.25;
  /// ... and their point-to-plane RMSE (m) is at most this. A rejected pass stays as recorded.
  double max_rmse_m = 0.0005;
  /// Threads for correspondences, normals and covariances; 0 uses all hardware threads.
  int threads = 0;

  /// Throws ConfigError naming the key (e.g. "max_correspondence") and the rule.
  void validate() const;
};

/// What happened to one pass.
struct PassCorrection {
  std::uint32_t pass = 0;  ///< index into SensorCloud::passes
  std::string name;
  bool is_reference = false;      ///< the first pass: not moved, the frame of the others
  std::size_t points = 0;         ///< its points in the cloud
  std::size_t source_points = 0;  ///< after voxel averaging (what was aligned)
  std::size_t target_points = 0;  ///< of the reference it was aligned to
  /// T_world_corrected_recorded: p_corrected = T_correction * p_recorded. Identity for the
  /// reference pass and for passes without points.
  Pose T_correction = Pose::Identity();
  bool converged = false;
  int iterations = 0;
  /// Fraction of the pass's (voxel-averaged) points within inlier_distance_m of the reference
  /// after the correction.
  double fitness = 0.0;
  /// RMSE (m) of the point-to-plane distances of those inliers.
  double inlier_rmse_m = 0.0;
  /// Fraction of the reference's points with a point of this pass within inlier_distance_m.
  double overlap = 0.0;
  /// The largest distance a point of the pass moves under T_correction (m).
  double max_shift_m = 0.0;
  /// How firmly the matches pin the pass's translation along its weakest direction: the smallest
  /// eigenvalue of the mean n n^T of the reference normals at the inliers, in [0, 1/3]. Near 0:
  /// every surface the pass sees faces about one way (a floor from above), so a slide along
  /// `weakest_direction` costs nothing and the correction there is not to be trusted; the
  /// fitness and RMSE cannot show that.
  double weakest_constraint = 0.0;
  Eigen::Vector3d weakest_direction = Eigen::Vector3d::Zero();  ///< unit, world frame
  /// Passed the quality gate; the correction was applied only then.
  bool accepted = false;
  double seconds = 0.0;  ///< wall time of this pass's alignment
};

struct RegistrationResult {
  SensorCloud cloud;                   ///< the input with the accepted corrections applied
  std::vector<PassCorrection> passes;  ///< one per pass of the cloud, in pass order
};

/// Aligns the passes (see RegistrationOptions). Passes without points are left alone (not
/// accepted, identity). Throws ConfigError for bad options and cellmap::Error for an inconsistent
/// cloud; a pass that fails to align is reported (accepted = false), not thrown. `progress`
/// counts the passes.
[[nodiscard]] RegistrationResult registerPasses(const SensorCloud& cloud,
                                                const RegistrationOptions& options,
                                                const ProgressCallback& progress = {});

/// Moves the points of pass `pass` and the sensor poses of its profiles by T_correction
/// (T_world_sensor <- T_correction * T_world_sensor).
void applyPassCorrection(SensorCloud& cloud, std::uint32_t pass, const Pose& T_correction);

/// The smallest eigenvalue (and its unit eigenvector) of the mean n n^T over the target normals n
/// nearest to the source points moved by T_source, those within inlier_m: how well
/// point-to-plane matching pins the translation along its weakest direction (0: not at all,
/// 1/3: equally in every direction). Zero when nothing matches.
struct TranslationConstraint {
  double weakest = 0.0;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
};
[[nodiscard]] TranslationConstraint translationConstraint(
    const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target_points,
    const std::vector<Eigen::Vector3d>& target_normals, const Pose& T_source, double inlier_m);

}  // namespace cellmap
