#include "stages/localization/icp.hpp"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>

#include "pipeline/core/error.hpp"

namespace cellmap {
namespace {

template <typename T>
ConfigError optionError(const std::string& key, const std::string& rule, T value) {
  return ConfigError(rule + ", got " + std::to_string(value),
                     Location{"", std::nullopt, "icp." + key});
}

pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const std::vector<Eigen::Vector3d>& points) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  for (const Eigen::Vector3d& p : points)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
  return cloud;
}

pcl::PointXYZ toPclPoint(const Eigen::Vector3d& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
}

/// Centroid of the points in each voxel, in order of first appearance (deterministic).
std::vector<Eigen::Vector3d> voxelAverage(const std::vector<Eigen::Vector3d>& points,
                                          double voxel_m) {
  if (voxel_m <= 0.0) return points;
  std::unordered_map<std::uint64_t, std::size_t> index;
  std::vector<Eigen::Vector3d> sums;
  std::vector<int> counts;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Array3i v = (p / voxel_m).array().floor().cast<int>();
    // 21 bits per axis: unique within +-1e6 voxels, far beyond any cell.
    const std::uint64_t key = (static_cast<std::uint64_t>(v.x() & 0x1fffff) << 42) |
                              (static_cast<std::uint64_t>(v.y() & 0x1fffff) << 21) |
                              static_cast<std::uint64_t>(v.z() & 0x1fffff);
    const auto [it, inserted] = index.try_emplace(key, sums.size());
    if (inserted) {
      sums.push_back(p);
      counts.push_back(1);
    } else {
      sums[it->second] += p;
      ++counts[it->second];
    }
  }
  for (std::size_t i = 0; i < sums.size(); ++i) sums[i] /= counts[i];
  return sums;
}

/// Unit normals from the principal components of each point's k nearest neighbours; zero where
/// the neighbourhood is too small to tell.
std::vector<Eigen::Vector3d> estimateNormals(const std::vector<Eigen::Vector3d>& points, int k) {
  std::vector<Eigen::Vector3d> normals(points.size(), Eigen::Vector3d::Zero());
  if (points.size() < 3) return normals;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(toPcl(points));
  std::vector<int> neighbours;
  std::vector<float> squared;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (tree.nearestKSearch(toPclPoint(points[i]), k, neighbours, squared) < 3) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const int j : neighbours) mean += points[j];
    mean /= static_cast<double>(neighbours.size());
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (const int j : neighbours)
      covariance += (points[j] - mean) * (points[j] - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    normals[i] = solver.eigenvectors().col(0);
  }
  return normals;
}

/// The rigid motion exp(delta) for delta = (rotation vector, translation).
Pose exponential(const Eigen::Matrix<double, 6, 1>& delta) {
  Pose T = Pose::Identity();
  const Eigen::Vector3d omega = delta.head<3>();
  const double angle = omega.norm();
  if (angle > 0.0) T.linear() = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
  T.translation() = delta.tail<3>();
  return T;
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
  if (scene.empty()) throw InputError("the scene holds no points");
  for (std::size_t i = 0; i < scene.size(); ++i)
    if (!scene[i].allFinite())
      throw InputError("scene point " + std::to_string(i) +
                       " is not finite; drop non-finite points when loading the scan");
  if (model.points.empty() || model.points.size() != model.normals.size())
    throw InputError("the model holds no samples, or not one normal per sample");
  if (!T_world_part_initial.matrix().allFinite())
    throw InputError("the initial pose is not finite");

  // The model is fixed in the part frame: one kd-tree over its samples serves every level.
  pcl::KdTreeFLANN<pcl::PointXYZ> model_tree;
  model_tree.setInputCloud(toPcl(model.points));

  Localization result;
  // ICP moves the scene into the part frame, so we estimate T_part_world.
  Pose T_part_world = T_world_part_initial.inverse();
  std::vector<int> nearest(1);
  std::vector<float> squared(1);

  for (const IcpLevel& level : options.schedule) {
    const std::vector<Eigen::Vector3d> points = voxelAverage(scene, level.voxel_m);
    const std::vector<Eigen::Vector3d> normals = estimateNormals(points, options.normal_neighbours);
    const double max_squared = level.max_correspondence_m * level.max_correspondence_m;
    result.converged = false;
    for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
      ++result.iterations;
      // Gauss-Newton on r = n_model . (T p - q) with T <- exp(delta) T; J = [(Tp x n)^T, n^T].
      Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
      int matches = 0;
      for (std::size_t i = 0; i < points.size(); ++i) {
        if (normals[i].isZero()) continue;
        const Eigen::Vector3d p = T_part_world * points[i];
        if (model_tree.nearestKSearch(toPclPoint(p), 1, nearest, squared) < 1) continue;
        const int j = nearest[0];
        if ((p - model.points[j]).squaredNorm() > max_squared) continue;
        const Eigen::Vector3d& n = model.normals[j];
        if (std::abs(n.dot(T_part_world.linear() * normals[i])) < options.min_normal_cos) continue;
        const double r = n.dot(p - model.points[j]);
        const double w =
            std::abs(r) <= options.huber_delta_m ? 1.0 : options.huber_delta_m / std::abs(r);
        Eigen::Matrix<double, 6, 1> J;
        J << p.cross(n), n;
        H.noalias() += w * J * J.transpose();
        g.noalias() += w * r * J;
        ++matches;
      }
      if (matches < 6) break;  // too few to fix six degrees of freedom: not converged
      // A little Levenberg-Marquardt damping keeps directions the surface leaves free bounded.
      H.diagonal().array() += 1e-9 * H.trace();
      const Eigen::Matrix<double, 6, 1> delta = H.ldlt().solve(-g);
      if (!delta.allFinite()) break;
      T_part_world = exponential(delta) * T_part_world;
      if (delta.head<3>().norm() < options.convergence_rotation_rad &&
          delta.tail<3>().norm() < options.convergence_translation_m) {
        result.converged = true;
        break;
      }
    }
  }
  result.T_world_part = T_part_world.inverse();

  // Quality at the final pose, on every scene point.
  const double max_squared = options.max_correspondence_m * options.max_correspondence_m;
  std::vector<Eigen::Vector3d> scene_in_part;
  scene_in_part.reserve(scene.size());
  std::size_t inliers = 0;
  double sum_squared = 0.0;
  for (const Eigen::Vector3d& point : scene) {
    const Eigen::Vector3d p = T_part_world * point;
    scene_in_part.push_back(p);
    if (model_tree.nearestKSearch(toPclPoint(p), 1, nearest, squared) < 1) continue;
    const int j = nearest[0];
    if ((p - model.points[j]).squaredNorm() > max_squared) continue;
    const double r = model.normals[j].dot(p - model.points[j]);
    sum_squared += r * r;
    ++inliers;
  }
  result.fitness = static_cast<double>(inliers) / static_cast<double>(scene.size());
  result.inlier_rmse_m = inliers > 0 ? std::sqrt(sum_squared / static_cast<double>(inliers)) : 0.0;

  pcl::KdTreeFLANN<pcl::PointXYZ> scene_tree;
  scene_tree.setInputCloud(toPcl(scene_in_part));
  std::size_t covered = 0;
  for (const Eigen::Vector3d& q : model.points)
    if (scene_tree.nearestKSearch(toPclPoint(q), 1, nearest, squared) == 1 &&
        squared[0] <= max_squared)
      ++covered;
  result.overlap = static_cast<double>(covered) / static_cast<double>(model.points.size());

  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace cellmap
