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
  alignment::validateSchedule(schedule, "icp");
}

Localization align(const std::vector<Eigen::Vector3d>& scene, const SampledModel& model,
                   const Pose& T_world_part_initial, const IcpOptions& options,
                   const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  options.validate();
  alignment::checkInputs(scene, model, T_world_part_initial);
  const int threads = alignment::threadCount(options.threads);

  // The model is fixed in the part frame: one kd-tree over its samples serves every level.
  const alignment::KdTree model_tree(model.points);

  Localization result;
  std::vector<Eigen::Vector3d> normals;
  const auto prepare = [&](const std::vector<Eigen::Vector3d>& points) {
    normals = alignment::estimateNormals(points, options.normal_neighbours, threads);
  };
  // Gauss-Newton on r = n_model . (T p - q) with T <- exp(delta) T; J = [(Tp x n)^T, n^T].
  const auto term = [&](std::size_t i, const Eigen::Vector3d& point, const Pose& T_part_world,
                        double max_squared, alignment::Matrix6& H, alignment::Vector6& g) {
    if (normals[i].isZero()) return false;
    const Eigen::Vector3d p = T_part_world * point;
    const int j = model_tree.nearest(p, max_squared, nullptr);
    if (j < 0) return false;
    const Eigen::Vector3d& n = model.normals[static_cast<std::size_t>(j)];
    if (std::abs(n.dot(T_part_world.linear() * normals[i])) < options.min_normal_cos) return false;
    const double r = n.dot(p - model.points[static_cast<std::size_t>(j)]);
    const double w =
        std::abs(r) <= options.huber_delta_m ? 1.0 : options.huber_delta_m / std::abs(r);
    alignment::Vector6 J;
    J << p.cross(n), n;
    H.selfadjointView<Eigen::Upper>().rankUpdate(J, w);
    g.noalias() += w * r * J;
    return true;
  };
  // ICP moves the scene into the part frame, so we estimate T_part_world.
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
