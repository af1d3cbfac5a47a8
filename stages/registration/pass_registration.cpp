#include "stages/registration/pass_registration.hpp"

// GCC 12 reports a false -Warray-bounds inside Eigen's SSE loads when PCL's registration headers
// instantiate Eigen::umeyama for float (a known GCC/Eigen issue; see tools/bench/localize).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/ndt.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "pipeline/core/error.hpp"
#include "stages/localization/alignment_support.hpp"
#include "stages/localization/gicp.hpp"
#include "stages/localization/icp.hpp"

namespace cellmap {
namespace {

using Points = std::vector<Eigen::Vector3d>;

template <typename T>
ConfigError optionError(const char* key, const std::string& rule, T value) {
  return ConfigError(rule + ", got " + std::to_string(value), Location{"", std::nullopt, key});
}

/// The points of every pass, world frame as recorded.
std::vector<Points> pointsByPass(const SensorCloud& cloud) {
  std::vector<Points> out(cloud.passes.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    out[cloud.profiles[cloud.profile[i]].pass].push_back(cloud.points[i].cast<double>());
  return out;
}

/// The aligned-to side: points with normals (ICP's residual, every method's quality metrics).
SampledModel makeTarget(const Points& points, double voxel_m, int threads) {
  SampledModel target;
  target.points = alignment::voxelAverage(points, voxel_m);
  target.normals =
      alignment::estimateNormals(target.points, IcpOptions{}.normal_neighbours, threads);
  return target;
}

std::vector<IcpLevel> schedule(const RegistrationOptions& o) {
  std::vector<IcpLevel> levels{{0.0, o.max_correspondence_m}};
  if (o.final_correspondence_m < o.max_correspondence_m)
    levels.push_back({0.0, o.final_correspondence_m});
  return levels;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const Points& points) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  for (const Eigen::Vector3d& p : points)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
  return cloud;
}

/// The correction of one pass and how the method ended.
struct Alignment {
  Pose T_correction = Pose::Identity();
  bool converged = false;
  int iterations = 0;
};

Alignment alignNdt(const Points& source, const SampledModel& target, const RegistrationOptions& o) {
  pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
  ndt.setResolution(static_cast<float>(o.ndt_resolution_m));
  ndt.setStepSize(o.ndt_step_size_m);
  // PCL compares the squared translation of an update with the epsilon, and the cosine of its
  // rotation angle with the rotation epsilon.
  ndt.setTransformationEpsilon(o.convergence_translation_m * o.convergence_translation_m);
  ndt.setTransformationRotationEpsilon(std::cos(o.convergence_rotation_rad));
  ndt.setMaximumIterations(o.max_iterations);
  ndt.setInputTarget(toPcl(target.points));
  ndt.setInputSource(toPcl(source));
  pcl::PointCloud<pcl::PointXYZ> aligned;
  ndt.align(aligned);
  Alignment a;
  a.T_correction.matrix() = ndt.getFinalTransformation().cast<double>();
  a.iterations = ndt.getFinalNumIteration();
  // PCL also flags "converged" when it ran out of iterations.
  a.converged = ndt.hasConverged() && a.iterations < o.max_iterations;
  return a;
}

/// IcpOptions or GicpOptions from the registration's keys (their other members keep their
/// defaults).
template <class Options>
Options localizationOptions(const RegistrationOptions& o, int threads) {
  Options out;
  out.max_correspondence_m = o.inlier_distance_m;
  out.max_iterations = o.max_iterations;
  out.convergence_translation_m = o.convergence_translation_m;
  out.convergence_rotation_rad = o.convergence_rotation_rad;
  out.schedule = schedule(o);
  out.threads = threads;
  return out;
}

Alignment alignPass(const Points& source, const SampledModel& target, const RegistrationOptions& o,
                    int threads) {
  if (o.method == RegistrationMethod::Ndt) return alignNdt(source, target, o);
  // The localization library aligns a scene to a model; here the scene is the pass and the
  // model the reference, so its T_part_world is the correction.
  const Localization l =
      o.method == RegistrationMethod::Icp
          ? align(source, target, Pose::Identity(), localizationOptions<IcpOptions>(o, threads))
          : alignGicp(source, target, Pose::Identity(),
                      localizationOptions<GicpOptions>(o, threads));
  return {l.T_world_part.inverse(), l.converged, l.iterations};
}

}  // namespace

void RegistrationOptions::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!(std::isfinite(voxel_m) && voxel_m >= 0.0))
    throw optionError("voxel", "must be >= 0", voxel_m);
  if (!positive(max_correspondence_m))
    throw optionError("max_correspondence", "must be > 0", max_correspondence_m);
  if (!positive(final_correspondence_m) || final_correspondence_m > max_correspondence_m)
    throw optionError("final_correspondence", "must be > 0 and <= max_correspondence",
                      final_correspondence_m);
  if (max_iterations < 1) throw optionError("max_iterations", "must be >= 1", max_iterations);
  if (!positive(convergence_translation_m))
    throw optionError("convergence_translation", "must be > 0", convergence_translation_m);
  if (!positive(convergence_rotation_rad))
    throw optionError("convergence_rotation", "must be > 0", convergence_rotation_rad);
  if (!positive(ndt_resolution_m)) throw optionError("resolution", "must be > 0", ndt_resolution_m);
  if (!positive(ndt_step_size_m)) throw optionError("step_size", "must be > 0", ndt_step_size_m);
  if (!positive(inlier_distance_m))
    throw optionError("inlier_distance", "must be > 0", inlier_distance_m);
  if (!(min_fitness >= 0.0 && min_fitness <= 1.0))
    throw optionError("min_fitness", "must be in [0, 1]", min_fitness);
  if (!positive(max_rmse_m)) throw optionError("max_rmse", "must be > 0", max_rmse_m);
  if (threads < 0) throw optionError("threads", "must be >= 0", threads);
}

void applyPassCorrection(SensorCloud& cloud, std::uint32_t pass, const Pose& T_correction) {
  const Eigen::Isometry3f T = T_correction.cast<float>();
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.profiles[cloud.profile[i]].pass == pass) cloud.points[i] = T * cloud.points[i];
  for (ProfileInfo& info : cloud.profiles)
    if (info.pass == pass) info.T_world_sensor = T_correction * info.T_world_sensor;
}

RegistrationResult registerPasses(const SensorCloud& cloud, const RegistrationOptions& options,
                                  const ProgressCallback& progress) {
  options.validate();
  checkConsistent(cloud);
  const int threads = alignment::threadCount(options.threads);
  const std::vector<Points> recorded = pointsByPass(cloud);

  RegistrationResult result;
  result.cloud = cloud;
  // The reference frame: the first pass with points. Sequentially, the target grows by every
  // accepted pass (its voxel-averaged points, corrected).
  Points aligned;
  SampledModel target;
  bool have_reference = false;
  ProgressTicker ticker(progress, cloud.passes.size(), "passes", 1);
  for (std::uint32_t p = 0; p < cloud.passes.size(); ++p, ticker.tick()) {
    PassCorrection c;
    c.pass = p;
    c.name = cloud.passes[p];
    c.points = recorded[p].size();
    if (c.points == 0) {
      result.passes.push_back(c);
      continue;
    }
    const auto start = std::chrono::steady_clock::now();
    const Points source = alignment::voxelAverage(recorded[p], options.voxel_m);
    c.source_points = source.size();
    if (!have_reference) {
      have_reference = true;
      c.is_reference = c.accepted = true;
      aligned = source;
      target = makeTarget(aligned, 0.0, threads);
      result.passes.push_back(c);
      continue;
    }
    c.target_points = target.points.size();
    const Alignment a = alignPass(source, target, options, threads);
    c.T_correction = a.T_correction;
    c.converged = a.converged;
    c.iterations = a.iterations;
    Localization quality;
    const alignment::KdTree target_tree(target.points);
    alignment::qualityMetrics(source, target, target_tree, c.T_correction,
                              options.inlier_distance_m, threads, quality);
    c.fitness = quality.fitness;
    c.inlier_rmse_m = quality.inlier_rmse_m;
    c.overlap = quality.overlap;
    const TranslationConstraint constraint = translationConstraint(
        source, target.points, target.normals, c.T_correction, options.inlier_distance_m);
    c.weakest_constraint = constraint.weakest;
    c.weakest_direction = constraint.direction;
    for (const Eigen::Vector3d& q : recorded[p])
      c.max_shift_m = std::max(c.max_shift_m, (c.T_correction * q - q).norm());
    c.accepted = c.converged && c.fitness >= options.min_fitness &&
                 c.inlier_rmse_m <= options.max_rmse_m && c.T_correction.matrix().allFinite();
    c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (c.accepted) {
      applyPassCorrection(result.cloud, p, c.T_correction);
      if (options.reference == RegistrationReference::Sequential) {
        for (const Eigen::Vector3d& q : source) aligned.push_back(c.T_correction * q);
        target = makeTarget(aligned, options.voxel_m, threads);
      }
    }
    result.passes.push_back(c);
  }
  return result;
}

TranslationConstraint translationConstraint(const std::vector<Eigen::Vector3d>& source,
                                            const std::vector<Eigen::Vector3d>& target_points,
                                            const std::vector<Eigen::Vector3d>& target_normals,
                                            const Pose& T_source, double inlier_m) {
  TranslationConstraint out;
  if (target_points.empty() || target_points.size() != target_normals.size()) return out;
  const alignment::KdTree tree(target_points);
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  std::size_t matches = 0;
  for (const Eigen::Vector3d& p : source) {
    const int j = tree.nearest(T_source * p, inlier_m * inlier_m, nullptr);
    if (j < 0) continue;
    const Eigen::Vector3d& n = target_normals[static_cast<std::size_t>(j)];
    if (n.isZero()) continue;
    sum += n * n.transpose();
    ++matches;
  }
  if (matches == 0) return out;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(sum / static_cast<double>(matches));
  out.weakest = std::max(0.0, solver.eigenvalues()(0));
  out.direction = solver.eigenvectors().col(0).normalized();
  return out;
}

}  // namespace cellmap
