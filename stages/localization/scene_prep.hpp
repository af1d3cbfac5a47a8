#pragma once
/// Scene preparation before localization: crop a region around the part's expected pose, remove
/// the support plane (RANSAC) and downsample. The result is a value with the counts of each step.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <optional>
#include <vector>

#include "pipeline/core/geometry.hpp"
#include "stages/localization/model.hpp"

namespace cellmap {

/// The axis-aligned bounding box of the model's vertices in the part frame (m). Throws InputError
/// if the model has no vertices.
[[nodiscard]] Eigen::AlignedBox3d partBox(const TriangleModel& model);

struct ScenePrepOptions {
  /// Where the part is expected (world frame). When set, only scene points inside `part_box`
  /// placed by this pose and grown by `margin_m` are kept; when empty, nothing is cropped.
  std::optional<Pose> T_world_part;
  /// The part's bounding box in the part frame (m), e.g. partBox(model); required for the crop.
  Eigen::AlignedBox3d part_box;
  /// Growth of the box on every side (m); covers the error of the expected pose ("crop_margin").
  double margin_m = 0.03;

  /// Removes the dominant plane (the table or pallet the part rests on).
  bool remove_plane = true;
  /// When set, only planes whose normal is within `plane_max_angle_rad` of this axis (world) are
  /// accepted; when empty, any plane is.
  std::optional<Eigen::Vector3d> up_axis;
  /// Largest angle (rad) between the plane normal and up_axis ("plane_max_angle").
  double plane_max_angle_rad = 0.1745;
  /// Points within this distance (m) of the plane are its inliers and removed ("plane_distance").
  double plane_distance_m = 0.002;
  /// The plane is removed only if it holds at least this fraction of the (cropped) points
  /// ("min_plane_fraction").
  double min_plane_fraction = 0.2;
  /// RANSAC iterations ("plane_iterations").
  int plane_iterations = 500;
  /// With up_axis set: planes found one after the other (each among the points the earlier ones
  /// left, each holding min_plane_fraction of the cropped points), of which the lowest along
  /// up_axis is the support and removed. In a crop around the part a large face of the part can
  /// hold more points than the table it rests on, but it lies above it. 1: the largest plane.
  int plane_candidates = 1;
  /// A support plane already known, (a, b, c, d) as PreparedScene::plane, e.g. found on a larger
  /// region: when set, its points within plane_distance_m are removed instead of those of a plane
  /// found by RANSAC, which in a crop around the part can be a large flat face of the part (it may
  /// hold more points there than the table). min_plane_fraction does not apply ("known_plane").
  std::optional<Eigen::Vector4d> known_plane;

  /// Voxel size (m) the remaining points are averaged to; 0 keeps every point ("voxel").
  double voxel_m = 0.0;

  /// Throws ConfigError naming the key (e.g. "crop_margin") and the rule.
  void validate() const;
};

/// The prepared scene (world frame, m) and what each step did.
struct PreparedScene {
  std::vector<Eigen::Vector3d> points;
  /// Per point, its sensor origin (the mean over a voxel's points) when origins were given.
  std::vector<Eigen::Vector3d> origins;
  std::size_t points_in = 0;
  std::size_t points_after_crop = 0;
  std::size_t plane_points_removed = 0;
  std::size_t points_out = 0;
  /// The removed plane as (a, b, c, d) with a x + b y + c z + d = 0 and (a, b, c) a unit vector;
  /// empty when no plane was removed.
  std::optional<Eigen::Vector4d> plane;
};

/// Crop, plane removal and downsampling, in this order; the points' sensor origins (one per scene
/// point, or none) follow them. Throws InputError on a non-finite scene point or an origin count
/// other than the point count, and ConfigError on invalid options. An empty scene gives an empty
/// result.
[[nodiscard]] PreparedScene prepareScene(const std::vector<Eigen::Vector3d>& scene,
                                         const ScenePrepOptions& options,
                                         const std::vector<Eigen::Vector3d>& origins = {});

}  // namespace cellmap
