#include "stages/profiles/point_file.hpp"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"

namespace cellmap {

std::vector<Eigen::Vector3d> readPoints(const std::filesystem::path& file, double scale) {
  const Location at{file.string(), std::nullopt, {}};
  if (!std::filesystem::is_regular_file(file)) throw InputError("no such file", at);
  const std::string ext = lowerExtension(file);
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  int rc = -1;
  if (ext == ".pcd") {
    rc = pcl::io::loadPCDFile(file.string(), cloud);
  } else if (ext == ".ply") {
    rc = pcl::io::loadPLYFile(file.string(), cloud);
  } else {
    throw InputError("expected a .pcd or .ply point cloud", at);
  }
  if (rc < 0) throw InputError("not a readable point cloud", at);
  std::vector<Eigen::Vector3d> points;
  points.reserve(cloud.size());
  for (const auto& p : cloud.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
      points.emplace_back(scale * p.x, scale * p.y, scale * p.z);
  if (points.empty()) throw InputError("holds no finite point", at);
  return points;
}

}  // namespace cellmap
