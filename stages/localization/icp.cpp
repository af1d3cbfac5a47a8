#include "stages/localization/icp.hpp"

#include <Eigen/Cholesky>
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
                     Location{"", std::nullopt, "icp." + key});
}

}  // namespace

void IcpOptions::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(max_correspondence_m))
    throw optionError("max_correspondence_m", "must be > 0", max_correspondence_m);
  if (max_iterations < 1) throw optionError("max_iterations", "must be >= 1", max_iterations);
  if (!(min_normal_cos >= 0.0 && min_normal_cos <= 1.0))
    throw optionError("min_normal_cos", "must be in [0, 1]", min_normal_cos);
  if (!positive(huber_delta_m)) throw optionError("huber_delta_m", "must be > 0", huber_delta_m);
  if (!positive(convergence_translation_m))
    throw optionError("convergence_translation_m", "must be > 0", convergence_translation_m);
  if (!positive(convergence_rotation_rad))
    throw optionError("convergence_rotation_rad", "must be > 0", convergence_rotation_rad);
  if (threads < 0) throw optionError("threads", "must be >= 0", threads);
  if (normal_neighbours < 3)
    throw optionError("normal_neighbours", "must be >= 3", normal_neighbours);
  if (schedule.empty())
    throw ConfigError("must hold at least one level", {"", std::nullopt, "icp.schedule"});
  for (std::size_t i = 0; i < schedule.size(); ++i) {
    const std::string level = "schedule[" + std::to_string(i) + "].";
    if (!(std::isfinite(schedule[i].voxel_m) && schedule[i].voxel_m >= 0.0))
      throw optionError(level + "voxel_m", "must be >= 0", schedule[i].voxel_m);
    if (!positive(schedule[i].max_correspondence_m))
      throw optionError(level + "max_correspondence_m", "must be > 0",
                        schedule[i].max_correspondence_m);
  }
}

Localization align(const std::vector<Eigen::Vector3d>& scene, const SampledModel& model,
                   const Pose& T_world_part_initial, const IcpOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  options.validate();
  alignment::checkInputs(scene, model, T_world_part_initial);
  const int threads = alignment::threadCount(options.threads);
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Matrix6 = Eigen::Matrix<double, 6, 6>;

  // The model is fixed in the part frame: one kd-tree over its samples serves every level.
  const alignment::KdTree model_tree(model.points);

  Localization result;
  // ICP moves the scene into the part frame, so we estimate T_part_world.
  Pose T_part_world = T_world_part_initial.inverse();
  std::vector<Matrix6> H_parts(static_cast<std::size_t>(threads));
  std::vector<Vector6> g_parts(static_cast<std::size_t>(threads));
  std::vector<int> match_parts(static_cast<std::size_t>(threads));

  for (const IcpLevel& level : options.schedule) {
    const std::vector<Eigen::Vector3d> points = alignment::voxelAverage(scene, level.voxel_m);
    const std::vector<Eigen::Vector3d> normals =
        alignment::estimateNormals(points, options.normal_neighbours, threads);
    const double max_squared = level.max_correspondence_m * level.max_correspondence_m;
    result.converged = false;
    for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
      ++result.iterations;
      // Gauss-Newton on r = n_model . (T p - q) with T <- exp(delta) T; J = [(Tp x n)^T, n^T].
      std::fill(H_parts.begin(), H_parts.end(), Matrix6::Zero());
      std::fill(g_parts.begin(), g_parts.end(), Vector6::Zero());
      std::fill(match_parts.begin(), match_parts.end(), 0);
      alignment::parallelFor(
          points.size(), threads, [&](std::size_t begin, std::size_t end, int worker) {
            Matrix6 H = Matrix6::Zero();
            Vector6 g = Vector6::Zero();
            int matches = 0;
            for (std::size_t i = begin; i < end; ++i) {
              if (normals[i].isZero()) continue;
              const Eigen::Vector3d p = T_part_world * points[i];
              const int j = model_tree.nearest(p, max_squared, nullptr);
              if (j < 0) continue;
              const Eigen::Vector3d& n = model.normals[j];
              if (std::abs(n.dot(T_part_world.linear() * normals[i])) < options.min_normal_cos)
                continue;
              const double r = n.dot(p - model.points[j]);
              const double w =
                  std::abs(r) <= options.huber_delta_m ? 1.0 : options.huber_delta_m / std::abs(r);
              Vector6 J;
              J << p.cross(n), n;
              H.selfadjointView<Eigen::Upper>().rankUpdate(J, w);
              g.noalias() += w * r * J;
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
      H.triangularView<Eigen::StrictlyLower>() = H.transpose();
      if (matches < 6) break;  // too few to fix six degrees of freedom: not converged
      // A little Levenberg-Marquardt damping keeps directions the surface leaves free bounded.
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
