#pragma once
/// Fine localization of the part in the scan: point-to-plane ICP of the scene points onto the
/// sampled model surface, coarse to fine, with distance and normal-angle rejection and a Huber
/// kernel. The result is a value with its quality metrics (STYLE 9).
#include <Eigen/Core>
#include <vector>

#include "pipeline/core/geometry.hpp"
#include "pipeline/core/progress_callback.hpp"
#include "stages/localization/model.hpp"

namespace cellmap {

/// One level of the coarse-to-fine schedule.
struct IcpLevel {
  /// Voxel size (m) the scene is averaged to on this level; 0 keeps every scene point.
  double voxel_m = 0.0;
  /// Scene points farther than this (m) from their nearest model sample are not matched.
  double max_correspondence_m = 0.003;
};

struct IcpOptions {
  /// Inlier distance (m) for the quality metrics at the final pose: fitness, inlier RMSE, overlap.
  double max_correspondence_m = 0.002;
  /// Gauss-Newton iterations per level at most.
  int max_iterations = 30;
  /// A match is rejected when |cos| of the angle between scene and model normal is below this.
  /// Scene normals are estimated without a viewpoint, so their sign is unknown.
  double min_normal_cos = 0.5;
  /// Width (m) of the Huber kernel on the point-to-plane residual.
  double huber_delta_m = 0.0005;
  /// A level has converged when an update moves the part by less than this (m) ...
  double convergence_translation_m = 1e-6;
  /// ... and rotates it by less than this (rad).
  double convergence_rotation_rad = 1e-6;
  /// Scene neighbours for the scene normal estimate (principal components).
  int normal_neighbours = 10;
  /// Coarse-to-fine levels, run in order; the defaults capture starts 20 mm and 10 degrees off.
  std::vector<IcpLevel> schedule = {{0.004, 0.04}, {0.002, 0.01}, {0.001, 0.003}};
  /// Threads for the correspondence search (one pool per step, not per point); 0 uses all
  /// hardware threads. Results depend on the thread count only through summation order.
  int threads = 0;

  /// Throws ConfigError naming the key (e.g. "icp.schedule[1].voxel_m") and the rule.
  void validate() const;
};

/// Where the part is and how well the scan supports it.
struct Localization {
  Pose T_world_part = Pose::Identity();
  /// The last level stopped on the convergence criteria, not on max_iterations or lack of matches.
  bool converged = false;
  /// Gauss-Newton iterations over all levels.
  int iterations = 0;
  /// Fraction of the scene points within max_correspondence_m of the model at the final pose.
  double fitness = 0.0;
  /// RMSE (m) of the point-to-plane distances of those inliers.
  double inlier_rmse_m = 0.0;
  /// Fraction of the model samples with a scene point within max_correspondence_m.
  double overlap = 0.0;
  /// Wall time of align() (s).
  double seconds = 0.0;
};

/// Aligns the scene (world frame, m) to the model (part frame) from an initial pose of the part in
/// the world. Throws InputError on a non-finite or empty scene, an empty model or a non-finite
/// initial pose, and ConfigError on invalid options. Non-convergence is reported in the result.
[[nodiscard]] Localization align(const std::vector<Eigen::Vector3d>& scene,
                                 const SampledModel& model, const Pose& T_world_part_initial,
                                 const IcpOptions& options, const ProgressCallback& progress = {});

}  // namespace cellmap
