#pragma once
/// Plain point clouds from files (a scene to localize a part in, a reference cloud, a world-frame
/// cloud pass of a dataset).
#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace cellmap {

/// A point cloud file's finite points and, where it has fields vp_x vp_y vp_z (as export.cloud
/// writes them), each point's sensor origin.
struct PointFile {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> origins;  ///< one per point, or empty
  std::vector<double> times;             ///< one per point where a time field was asked for
  std::vector<std::size_t> index;        ///< per point: its index in the file, for messages
  std::size_t slots = 0;                 ///< the points the file holds, NaN ones too
};

/// What readPointFile() reads besides x y z.
struct PointFileOptions {
  double scale = 1.0;                   ///< times the coordinates and origins (1e-3 for mm)
  std::string time_field;               ///< a per-point time field (s) to read; empty: none
  std::string time_key = "time_field";  ///< what names the time field, for the message
};

/// Reads a .pcd or .ply file as readPoints() does, with the sensor origins if it has them. Throws
/// InputError naming the file also when a kept point's origin is not finite, when the file has
/// some but not all of vp_x vp_y vp_z, or when options.time_field is given and the file has no
/// such field or a kept point's time is not finite.
[[nodiscard]] PointFile readPointFile(const std::filesystem::path& file,
                                      const PointFileOptions& options);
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
