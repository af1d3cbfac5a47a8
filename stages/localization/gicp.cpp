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
  if (schedule.empty())
    throw ConfigError("must hold at least one level", {"", std::nullopt, "gicp.schedule"});
  for (std::size_t i = 0; i < schedule.size(); ++i) {
    const std::string level = "schedule[" + std::to_string(i) + "].";
    if (!(std::isfinite(schedule[i].voxel_m) && schedule[i].voxel_m >= 0.0))
      throw optionError(level + "voxel_m", "must be >= 0", schedule[i].voxel_m);
    if (!positive(schedule[i].max_correspondence_m))
      throw optionError(level + "max_correspondence_m", "must be > 0",
                        schedule[i].max_correspondence_m);
  }
}

Localization alignGicp(const std::vector<Eigen::Vector3d>& scene, const SampledModel& model,
                       const Pose& T_world_part_initial, const GicpOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  options.validate();
  alignment::checkInputs(scene, model, T_world_part_initial);
  const int threads = alignment::threadCount(options.threads);
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  using Matrix36 = Eigen::Matrix<double, 3, 6>;

  const alignment::KdTree model_tree(model.points);
  const std::vector<Eigen::Matrix3d> model_covariances =
      surfaceCovariances(model.points, options.covariance_neighbours, options.epsilon, threads);
  // Scaling the information by 2 epsilon makes the residual the plane distance (m) when both
  // planes agree, so that the Huber width is in metres.
  const double information_scale = 2.0 * options.epsilon;

  Localization result;
  Pose T_part_world = T_world_part_initial.inverse();
  std::vector<Matrix6> H_parts(static_cast<std::size_t>(threads));
  std::vector<Vector6> g_parts(static_cast<std::size_t>(threads));
  std::vector<int> match_parts(static_cast<std::size_t>(threads));

  for (const IcpLevel& level : options.schedule) {
    const std::vector<Eigen::Vector3d> points = alignment::voxelAverage(scene, level.voxel_m);
    const std::vector<Eigen::Matrix3d> covariances =
        surfaceCovariances(points, options.covariance_neighbours, options.epsilon, threads);
    const double max_squared = level.max_correspondence_m * level.max_correspondence_m;
    result.converged = false;
    for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
      ++result.iterations;
      // Gauss-Newton on d = T p - q with T <- exp(delta) T: J = [-[Tp]x, I], weight
      // M = (R C_p R^T + C_q)^-1 held fixed over the step.
      std::fill(match_parts.begin(), match_parts.end(), 0);
      std::fill(H_parts.begin(), H_parts.end(), Matrix6::Zero());
      std::fill(g_parts.begin(), g_parts.end(), Vector6::Zero());
      const Eigen::Matrix3d R = T_part_world.linear();
      alignment::parallelFor(
          points.size(), threads, [&](std::size_t begin, std::size_t end, int worker) {
            Matrix6 H = Matrix6::Zero();
            Vector6 g = Vector6::Zero();
            int matches = 0;
            for (std::size_t i = begin; i < end; ++i) {
              if (covariances[i].isZero()) continue;
              const Eigen::Vector3d p = T_part_world * points[i];
              const int j = model_tree.nearest(p, max_squared, nullptr);
              if (j < 0 || model_covariances[j].isZero()) continue;
              const Eigen::Vector3d d = p - model.points[j];
              const Eigen::Matrix3d M =
                  information_scale *
                  (R * covariances[i] * R.transpose() + model_covariances[j]).inverse();
              const double e = std::sqrt(std::max(0.0, d.dot(M * d)));
              const double w = e <= options.huber_delta_m ? 1.0 : options.huber_delta_m / e;
              Matrix36 J;
              J.leftCols<3>() = -skew(p);
              J.rightCols<3>().setIdentity();
              const Matrix36 MJ = M * J;
              H.noalias() += w * J.transpose() * MJ;
              g.noalias() += w * MJ.transpose() * d;
              ++matches;
            }
            H_parts[worker] = H;
            g_parts[worker] = g;
            match_parts[worker] = matches;
          });
      Matrix6 H = Matrix6::Zero();
      Vector6 g = Vector6::Zero();
      int matches = 0;
      for (int w = 0; w < threads; ++w) {
        H += H_parts[w];
        g += g_parts[w];
        matches += match_parts[w];
      }
      if (matches < 6) break;  // too few to fix six degrees of freedom: not converged
      H.diagonal().array() += 1e-9 * H.trace();
      const Vector6 delta = H.ldlt().solve(-g);
      if (!delta.allFinite()) break;
      T_part_world = alignment::exponential(delta) * T_part_world;
      if (delta.head<3>().norm() < options.convergence_rotation_rad &&
          delta.tail<3>().norm() < options.convergence_translation_m) {
        result.converged = true;
        break;
      }
    }
  }
  result.T_world_part = T_part_world.inverse();
  alignment::qualityMetrics(scene, model, model_tree, T_part_world, options.max_correspondence_m,
                            threads, result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace cellmap
