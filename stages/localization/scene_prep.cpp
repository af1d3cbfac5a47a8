#include "stages/localization/scene_prep.hpp"

#include "stages/localization/alignment_support.hpp"

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "pipeline/core/error.hpp"

namespace cellmap {
namespace {

template <typename T>
ConfigError optionError(const std::string& key, const std::string& rule, T value) {
  return ConfigError(rule + ", got " + std::to_string(value), Location{"", std::nullopt, key});
}

/// The points (and their origins, if any) farther than `distance` from the plane (unit normal).
std::size_t keepOffPlane(const Eigen::Vector4d& plane, double distance,
                         std::vector<Eigen::Vector3d>& points,
                         std::vector<Eigen::Vector3d>& origins) {
  std::vector<Eigen::Vector3d> kept, kept_origins;
  kept.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (std::abs(plane.head<3>().dot(points[i]) + plane.w()) > distance) {
      kept.push_back(points[i]);
      if (!origins.empty()) kept_origins.push_back(origins[i]);
    }
  const std::size_t removed = points.size() - kept.size();
  points = std::move(kept);
  origins = std::move(kept_origins);
  return removed;
}

/// The dominant plane of the points by RANSAC (unit normal), if one is found. A plane is found
/// as well among every k-th of a million points as among all of them, in a fraction of the
/// time: at most 50 000 evenly strided points are searched (the caller removes its inliers
/// among all).
std::optional<Eigen::Vector4d> ransacPlane(const std::vector<Eigen::Vector3d>& points,
                                           const ScenePrepOptions& options) {
  constexpr std::size_t kMaxSearched = 50000;
  const std::size_t stride = (points.size() + kMaxSearched - 1) / kMaxSearched;
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size() / stride + 1);
  for (std::size_t i = 0; i < points.size(); i += stride)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(points[i].x()),
                                   static_cast<float>(points[i].y()),
                                   static_cast<float>(points[i].z())));
  pcl::SACSegmentation<pcl::PointXYZ> segmentation;
  segmentation.setOptimizeCoefficients(true);
  segmentation.setMethodType(pcl::SAC_RANSAC);
  segmentation.setDistanceThreshold(options.plane_distance_m);
  segmentation.setMaxIterations(options.plane_iterations);
  if (options.up_axis) {
    const Eigen::Vector3d up = options.up_axis->normalized();
    segmentation.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    segmentation.setAxis(up.cast<float>());
    segmentation.setEpsAngle(options.plane_max_angle_rad);
  } else {
    segmentation.setModelType(pcl::SACMODEL_PLANE);
  }
  segmentation.setInputCloud(cloud);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  segmentation.segment(inliers, coefficients);
  if (coefficients.values.size() != 4 || inliers.indices.empty()) return std::nullopt;
  Eigen::Vector4d plane(coefficients.values[0], coefficients.values[1], coefficients.values[2],
                        coefficients.values[3]);
  const double norm = plane.head<3>().norm();
  if (!(norm > 0.0 && std::isfinite(norm))) return std::nullopt;
  return Eigen::Vector4d(plane / norm);
}

}  // namespace

Eigen::AlignedBox3d partBox(const TriangleModel& model) {
  if (model.vertices.empty()) throw InputError("the part model has no vertices");
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : model.vertices) box.extend(v);
  return box;
}

void ScenePrepOptions::validate() const {
  if (!(std::isfinite(margin_m) && margin_m >= 0.0))
    throw optionError("crop_margin", "must be a finite distance >= 0 (m)", margin_m);
  if (T_world_part) {
    if (!T_world_part->matrix().allFinite())
      throw ConfigError("must be a finite pose", Location{"", std::nullopt, "crop_pose"});
    if (part_box.isEmpty() || !part_box.min().allFinite() || !part_box.max().allFinite())
      throw ConfigError("must be a finite, non-empty box when cropping around a pose",
                        Location{"", std::nullopt, "crop_box"});
  }
  if (up_axis && !(up_axis->allFinite() && up_axis->norm() > 1e-12))
    throw ConfigError("must be a finite non-zero vector", Location{"", std::nullopt, "up_axis"});
  if (!(std::isfinite(plane_max_angle_rad) && plane_max_angle_rad > 0.0 &&
        plane_max_angle_rad <= M_PI / 2))
    throw optionError("plane_max_angle", "must be in (0, pi/2] (rad)", plane_max_angle_rad);
  if (!(std::isfinite(plane_distance_m) && plane_distance_m > 0.0))
    throw optionError("plane_distance", "must be a finite distance > 0 (m)", plane_distance_m);
  if (!(min_plane_fraction >= 0.0 && min_plane_fraction <= 1.0))
    throw optionError("min_plane_fraction", "must be in [0, 1]", min_plane_fraction);
  if (plane_iterations < 1) throw optionError("plane_iterations", "must be >= 1", plane_iterations);
  if (plane_candidates < 1) throw optionError("plane_candidates", "must be >= 1", plane_candidates);
  if (known_plane &&
      !(known_plane->allFinite() && std::abs(known_plane->head<3>().norm() - 1.0) < 1e-6))
    throw ConfigError("must be finite with a unit normal (a, b, c)",
                      Location{"", std::nullopt, "known_plane"});
  if (!(std::isfinite(voxel_m) && voxel_m >= 0.0))
    throw optionError("voxel", "must be a finite size >= 0 (m; 0 = off)", voxel_m);
}

PreparedScene prepareScene(const std::vector<Eigen::Vector3d>& scene,
                           const ScenePrepOptions& options,
                           const std::vector<Eigen::Vector3d>& origins) {
  options.validate();
  if (!origins.empty() && origins.size() != scene.size())
    throw InputError(std::to_string(origins.size()) + " sensor origins for " +
                     std::to_string(scene.size()) + " scene points");
  for (std::size_t i = 0; i < scene.size(); ++i)
    if (!scene[i].allFinite())
      throw InputError("scene point " + std::to_string(i) + " is not finite");

  PreparedScene result;
  result.points_in = scene.size();

  std::vector<Eigen::Vector3d> points, point_origins;
  if (options.T_world_part) {
    // Test in the part frame: the box is axis-aligned there.
    const Pose T_part_world = options.T_world_part->inverse();
    const Eigen::Vector3d grow = Eigen::Vector3d::Constant(options.margin_m);
    const Eigen::AlignedBox3d box(options.part_box.min() - grow, options.part_box.max() + grow);
    // One allocation: fresh memory is slow to touch, and a million points are 24 MB.
    points.reserve(scene.size());
    if (!origins.empty()) point_origins.reserve(scene.size());
    for (std::size_t i = 0; i < scene.size(); ++i)
      if (box.contains(T_part_world * scene[i])) {
        points.push_back(scene[i]);
        if (!origins.empty()) point_origins.push_back(origins[i]);
      }
  } else {
    points = scene;
    point_origins = origins;
  }
  result.points_after_crop = points.size();
  if (points.size() < points.capacity() / 2) {  // do not keep a whole scan's memory for a crop
    points.shrink_to_fit();
    point_origins.shrink_to_fit();
  }

  if (options.remove_plane && options.known_plane) {
    result.plane_points_removed =
        keepOffPlane(*options.known_plane, options.plane_distance_m, points, point_origins);
    result.plane = options.known_plane;
  } else if (options.remove_plane && points.size() >= 3) {
    const int tries = options.up_axis ? options.plane_candidates : 1;
    const double min_removed = options.min_plane_fraction * static_cast<double>(points.size());
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : points) centre += p / static_cast<double>(points.size());
    std::optional<Eigen::Vector4d> support;
    double support_below_centre = 0.0;
    std::vector<Eigen::Vector3d> rest = points, rest_origins;
    for (int k = 0; k < tries && rest.size() >= 3; ++k) {
      std::optional<Eigen::Vector4d> plane = ransacPlane(rest, options);
      if (!plane) break;
      // Inliers by the (double) plane: the same rule for every point.
      if (static_cast<double>(keepOffPlane(*plane, options.plane_distance_m, rest, rest_origins)) <
          min_removed)
        break;
      if (options.up_axis && plane->head<3>().dot(*options.up_axis) < 0.0) *plane = -*plane;
      const double below_centre = plane->head<3>().dot(centre) + plane->w();
      if (!support || below_centre > support_below_centre) {
        support = plane;
        support_below_centre = below_centre;
      }
    }
    if (support) {
      result.plane_points_removed =
          keepOffPlane(*support, options.plane_distance_m, points, point_origins);
      result.plane = support;
    }
  }

  if (options.voxel_m > 0.0) {
    result.points = alignment::voxelAverage(points, options.voxel_m, point_origins, result.origins);
  } else {
    result.points = std::move(points);
    result.origins = std::move(point_origins);
  }
  result.points_out = result.points.size();
  return result;
}

}  // namespace cellmap
