#pragma once
/// Writing a SensorCloud as a point cloud file that every PCL tool (pcl_viewer, CloudCompare,
/// MeshLab) opens, keeping each point's ray.
#include <filesystem>

#include "pipeline/core/progress_callback.hpp"
#include "pipeline/core/sensor_cloud.hpp"

namespace cellmap {

// clang-format off
/// Writes the cloud to `.pcd` (binary_compressed) or `.ply` (binary little endian), atomically
/// (temporary file beside the target, then rename). One record per point, all fields 4 bytes:
///
///   x y z        float32  world frame, m
///   intensity    float32  only if the cloud carries intensity
///   vp_x vp_y vp_z float32 the point's sensor origin, m (PCL's viewpoint fields, as in
///                         pcl::PointWithViewpoint); absent when the cloud has no origins
///                         (a world cloud imported without them)
///   pass         uint32   index into cloud.passes (the order the passes were loaded in)
///   profile      uint32   row of the point's profile within its pass
///
/// so PCL's PointXYZ / PointXYZI readers take the file as is (the extra fields are skipped). An
/// empty cloud gives a valid empty file (.pcd: `DATA binary`, as PCL cannot compress nothing).
// clang-format on
/// Throws Error naming the file for an unknown extension (allowed: .pcd, .ply) or a failed write;
/// a failed write leaves an existing file at `path` untouched.
/// `progress` counts the points converted, then the bytes written.
void writeCloud(const SensorCloud& cloud, const std::filesystem::path& path,
                const ProgressCallback& progress = {});

}  // namespace cellmap
