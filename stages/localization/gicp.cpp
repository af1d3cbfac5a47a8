#include "stages/localization/gicp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "pipeline/core/error.hpp"
#include "stages/localization/alignment_support.hpp"

namespace cellmap {
namespace {

template <typename T>
ConfigError optionError(const std::string& key, const std::string& rule, T value) {
  return ConfigError(rule + ", got " + std::to_string(value),
                     Location{"", std::nullopt, "gicp." + key});
}

/// Regularized covariances R diag(epsilon, 1, 1) R^T from the k nearest neighbours, R the
/// principal axes (smallest first); zero where the neighbourhood is too small to tell.
std::vector<Eigen::Matrix3d> surfaceCovariances(const std::vector<Eigen::Vector3d>& points, int k,
                                                double epsilon, int threads) {
  std::vector<Eigen::Matrix3d> covariances = alignment::principalAxes(points, k, threads);
  const Eigen::Vector3d shape(epsilon, 1.0, 1.0);
  for (Eigen::Matrix3d& R : covariances)
    if (!R.isZero()) R = R * shape.asDiagonal() * R.transpose();
  return covariances;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

}  // namespace

void GicpOptions::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(max_correspondence_m))
    throw optionError("max_correspondence_m", "must be > 0", max_correspondence_m);
  if (max_iterations < 1) throw optionError("max_iterations", "must be >= 1", max_iterations);
  if (covariance_neighbours < 3)
    throw optionError("covariance_neighbours", "must be >= 3", covariance_neighbours);
  if (!(std::isfinite(epsilon) && epsilon > 0.0 && epsilon <= 1.0))
    throw optionError("epsilon", "must be in (0, 1]", epsilon);
  if (!positive(huber_delta_m)) throw optionError("huber_delta_m", "must be > 0", huber_delta_m);
  if (!positive(convergence_translation_m))
    throw optionError("convergence_translation_m", "must be > 0", convergence_translation_m);
  if (!positive(convergence_rotation_rad))
    throw optionError("convergence_rotation_rad", "must be > 0", convergence_rotation_rad);
  if (threads < 0) throw optionError("threads", "must be >= 0", threads);
  alignment::validateSchedule(schedule, "gicp");
}

Localization alignGicp(const std::vector<Eigen::Vector3d>& scene, const SampledModel& model,
                       const Pose& T_world_part_initial, const GicpOptions& options,
                       const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  options.validate();
  alignment::checkInputs(scene, model, T_world_part_initial);
  const int threads = alignment::threadCount(options.threads);
  using Matrix36 = Eigen::Matrix<double, 3, 6>;

  const alignment::KdTree model_tree(model.points);
  const std::vector<Eigen::Matrix3d> model_covariances =
      surfaceCovariances(model.points, options.covariance_neighbours, options.epsilon, threads);
  // Scaling the information by 2 epsilon makes the residual the plane distance (m) when both
  // planes agree, so that the Huber width is in metres.
  const double information_scale = 2.0 * options.epsilon;

  Localization result;
  std::vector<Eigen::Matrix3d> covariances;
  const auto prepare = [&](const std::vector<Eigen::Vector3d>& points) {
    covariances =
        surfaceCovariances(points, options.covariance_neighbours, options.epsilon, threads);
  };
  // Gauss-Newton on d = T p - q with T <- exp(delta) T: J = [-[Tp]x, I], weight
  // M = (R C_p R^T + C_q)^-1 held fixed over the step.
  const auto term = [&](std::size_t i, const Eigen::Vector3d& point, const Pose& T_part_world,
                        double max_squared, alignment::Matrix6& H, alignment::Vector6& g) {
    if (covariances[i].isZero()) return false;
    const Eigen::Vector3d p = T_part_world * point;
    const int j = model_tree.nearest(p, max_squared, nullptr);
    if (j < 0 || model_covariances[static_cast<std::size_t>(j)].isZero()) return false;
    const Eigen::Matrix3d R = T_part_world.linear();
    const Eigen::Vector3d d = p - model.points[static_cast<std::size_t>(j)];
    const Eigen::Matrix3d M = information_scale * (R * covariances[i] * R.transpose() +
                                                   model_covariances[static_cast<std::size_t>(j)])
                                                      .inverse();
    const double e = std::sqrt(std::max(0.0, d.dot(M * d)));
    const double w = e <= options.huber_delta_m ? 1.0 : options.huber_delta_m / e;
    Matrix36 J;
    J.leftCols<3>() = -skew(p);
    J.rightCols<3>().setIdentity();
    const Matrix36 MJ = M * J;
    H.noalias() += w * J.transpose() * MJ;
    g.noalias() += w * MJ.transpose() * d;
    return true;
  };
  const Pose T_part_world = alignment::coarseToFine(
      scene, options.schedule,
      {options.max_iterations, options.convergence_translation_m, options.convergence_rotation_rad},
      threads, T_world_part_initial.inverse(), prepare, term, result, progress);
  result.T_world_part = T_part_world.inverse();
  alignment::qualityMetrics(scene, model, model_tree, T_part_world, options.max_correspondence_m,
                            threads, result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace cellmap
