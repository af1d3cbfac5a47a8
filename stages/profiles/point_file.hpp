#pragma once
/// Plain point clouds from files (a scene to localize a part in, a reference cloud).
#include <Eigen/Core>
#include <filesystem>
#include <vector>

namespace cellmap {

/// A point cloud file's finite points and, where it has fields vp_x vp_y vp_z (as export.cloud
/// writes them), each point's sensor origin.
struct PointFile {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> origins;  ///< one per point, or empty
};

/// Reads a .pcd or .ply file as readPoints() does, with the sensor origins if it has them. Throws
/// InputError naming the file also when a kept point's origin is not finite.
[[nodiscard]] PointFile readPointFile(const std::filesystem::path& file, double scale = 1.0);

/// The points of a .pcd or .ply file (fields x y z), times `scale` (1e-3 for mm). A point with a
/// NaN coordinate is no return and dropped; an infinite coordinate is refused. Both are read by
/// cellmap's own readers: a .pcd by pipeline/io/pcd.hpp (x y z of any numeric type, COUNT 1), a
/// .ply by pipeline/io/ply.hpp (its vertices' x y z of any type, vp_x vp_y vp_z where all three
/// are there; faces and other elements read past). Throws InputError naming the file if it is
/// missing, unreadable or malformed, not .pcd/.ply, or holds no finite point.
[[nodiscard]] std::vector<Eigen::Vector3d> readPoints(const std::filesystem::path& file,
                                                      double scale = 1.0);

}  // namespace cellmap
