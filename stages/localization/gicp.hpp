#pragma once
/// Fine localization by Generalized-ICP (plane-to-plane, Segal et al. 2009): every scene point and
/// every model sample gets a covariance from its k nearest neighbours, flattened to the surface
/// (eigenvalues epsilon, 1, 1 along normal, tangents); a match contributes its Mahalanobis
/// distance under the sum of both covariances, minimized by Gauss-Newton on SE(3), coarse to fine,
/// with a Huber kernel. The result is the same Localization value as point-to-plane ICP's.
#include <Eigen/Core>
#include <vector>

#include "pipeline/core/geometry.hpp"
#include "stages/localization/icp.hpp"
#include "stages/localization/model.hpp"

namespace cellmap {

struct GicpOptions {
  /// Inlier distance (m) for the quality metrics at the final pose: fitness, inlier RMSE, overlap.
  double max_correspondence_m = 0.002;
  /// Gauss-Newton iterations per level at most.
  int max_iterations = 30;
  /// Neighbours (scene and model alike) for each point's covariance.
  int covariance_neighbours = 20;
  /// Variance along the normal relative to the tangential ones (surface regularization).
  double epsilon = 1e-3;
  /// Width (m) of the Huber kernel on the Mahalanobis residual, scaled so that it is the
  /// point-to-plane distance when both planes agree.
  double huber_delta_m = 0.0005;
  /// A level has converged when an update moves the part by less than this (m) ...
  double convergence_translation_m = 1e-6;
  /// ... and rotates it by less than this (rad).
  double convergence_rotation_rad = 1e-6;
  /// Coarse-to-fine levels, run in order; the defaults capture starts 20 mm and 10 degrees off.
  std::vector<IcpLevel> schedule = {{0.004, 0.04}, {0.002, 0.01}, {0.001, 0.003}};
  /// Threads for covariances and correspondences; 0 uses all hardware threads.
  int threads = 0;

  /// Throws ConfigError naming the key (e.g. "gicp.max_iterations") and the rule.
  void validate() const;
};

/// Aligns the scene (world frame, m) to the model (part frame) by Generalized-ICP from an initial
/// pose of the part in the world. Throws InputError on a non-finite or empty scene, an empty model
/// or a non-finite initial pose, and ConfigError on invalid options. Non-convergence is reported
/// in the result; fitness and inlier RMSE are point-to-plane, as for align().
[[nodiscard]] Localization alignGicp(const std::vector<Eigen::Vector3d>& scene,
                                     const SampledModel& model, const Pose& T_world_part_initial,
                                     const GicpOptions& options,
                                     const ProgressCallback& progress = {});

}  // namespace cellmap
