#include "stages/profiles/point_file.hpp"

#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"

namespace cellmap {

PointFile readPointFile(const std::filesystem::path& file, double scale) {
  const Location at{file.string(), std::nullopt, {}};
  if (!std::filesystem::is_regular_file(file)) throw InputError("no such file", at);
  const std::string ext = lowerExtension(file);
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  if (ext == ".pcd") {
    rc = pcl::io::loadPCDFile(file.string(), blob);
  } else if (ext == ".ply") {
    rc = pcl::io::loadPLYFile(file.string(), blob);
  } else {
    throw InputError("expected a .pcd or .ply point cloud", at);
  }
  if (rc < 0) throw InputError("not a readable point cloud", at);
  const auto has = [&blob](const char* name) {
    for (const auto& f : blob.fields)
      if (f.name == name) return true;
    return false;
  };
  if (!has("x") || !has("y") || !has("z")) throw InputError("has no fields x y z", at);
  const bool with_origins = has("vp_x") && has("vp_y") && has("vp_z");
  pcl::PointCloud<pcl::PointWithViewpoint> cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  PointFile out;
  out.points.reserve(cloud.size());
  for (const auto& p : cloud.points) {
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) continue;
    if (with_origins && !(std::isfinite(p.vp_x) && std::isfinite(p.vp_y) && std::isfinite(p.vp_z)))
      throw InputError("point " + std::to_string(out.points.size()) +
                           " has a non-finite sensor origin (vp_x vp_y vp_z)",
                       at);
    out.points.emplace_back(scale * p.x, scale * p.y, scale * p.z);
    if (with_origins) out.origins.emplace_back(scale * p.vp_x, scale * p.vp_y, scale * p.vp_z);
  }
  if (out.points.empty()) throw InputError("holds no finite point", at);
  return out;
}

std::vector<Eigen::Vector3d> readPoints(const std::filesystem::path& file, double scale) {
  return readPointFile(file, scale).points;
}

}  // namespace cellmap
