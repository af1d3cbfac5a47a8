#include "stages/export/cloud_writer.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/progress.hpp"

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "cloud_writer writes the host's bytes as little endian"
#endif

namespace cellmap {

namespace {

/// The documented record layout (cloud_writer.hpp), as one PCLPointCloud2.
pcl::PCLPointCloud2 toPointCloud2(const SensorCloud& cloud, const ProgressCallback& progress) {
  checkConsistent(cloud);
  pcl::PCLPointCloud2 out;
  std::vector<std::pair<std::string, std::uint8_t>> fields = {{"x", pcl::PCLPointField::FLOAT32},
                                                              {"y", pcl::PCLPointField::FLOAT32},
                                                              {"z", pcl::PCLPointField::FLOAT32}};
  if (cloud.hasIntensity()) fields.emplace_back("intensity", pcl::PCLPointField::FLOAT32);
  // A cloud without origins writes none: vp_x vp_y vp_z of identity poses would read back as
  // origins at the world origin.
  const bool origins = cloud.hasOrigins();
  if (origins)
    for (const char* name : {"vp_x", "vp_y", "vp_z"})
      fields.emplace_back(name, pcl::PCLPointField::FLOAT32);
  fields.emplace_back("pass", pcl::PCLPointField::UINT32);
  fields.emplace_back("profile", pcl::PCLPointField::UINT32);
  std::uint32_t offset = 0;
  for (const auto& [name, type] : fields) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    out.fields.push_back(f);
    offset += 4;
  }
  out.point_step = offset;
  out.width = static_cast<std::uint32_t>(cloud.size());
  out.height = 1;
  out.row_step = out.point_step * out.width;
  out.is_dense = true;
  out.is_bigendian = false;
  out.data.resize(static_cast<std::size_t>(out.row_step));

  std::uint8_t* p = out.data.data();
  ProgressTicker ticker(progress, cloud.size(), "points");
  for (std::size_t i = 0; i < cloud.size(); ++i, ticker.tick()) {
    const ProfileInfo& info = cloud.profiles[cloud.profile[i]];
    const Eigen::Vector3f origin = info.origin().cast<float>();
    float f[7];
    int n = 0;
    f[n++] = cloud.points[i].x();
    f[n++] = cloud.points[i].y();
    f[n++] = cloud.points[i].z();
    if (cloud.hasIntensity()) f[n++] = cloud.intensity[i];
    if (origins) {
      f[n++] = origin.x();
      f[n++] = origin.y();
      f[n++] = origin.z();
    }
    std::memcpy(p, f, sizeof(float) * static_cast<std::size_t>(n));
    p += sizeof(float) * static_cast<std::size_t>(n);
    const std::uint32_t ids[2] = {info.pass, info.index};
    std::memcpy(p, ids, sizeof ids);
    p += sizeof ids;
  }
  return out;
}

}  // namespace

namespace {

/// A binary little-endian PLY with one vertex property per field, written by hand: PCL's PLY
/// writer does not report a failed write, which would defeat the atomic rename.
bool writePly(const std::filesystem::path& file, const pcl::PCLPointCloud2& blob,
              const ProgressCallback& progress) {
  std::ofstream file_out(file, std::ios::binary | std::ios::trunc);
  if (!file_out) return false;
  CountingStreambuf counted(file_out.rdbuf(), progress, blob.data.size());
  std::ostream out(&counted);
  out << "ply\nformat binary_little_endian 1.0\n"
      << "comment cellmap point cloud: world frame, m; origin_* = sensor origin of the point's "
         "profile\n"
      << "element vertex " << blob.width * blob.height << "\n";
  for (const auto& f : blob.fields)
    out << "property " << (f.datatype == pcl::PCLPointField::UINT32 ? "uint" : "float") << " "
        << f.name << "\n";
  out << "end_header\n";
  out.write(reinterpret_cast<const char*>(blob.data.data()),
            static_cast<std::streamsize>(blob.data.size()));
  out.flush();
  file_out.close();
  return out && file_out;
}

bool writePcd(const std::filesystem::path& file, const pcl::PCLPointCloud2& blob) {
  const Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  const Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  pcl::PCDWriter writer;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) return false;
  if (blob.data.empty()) {
    // PCL refuses to compress nothing; an empty binary PCD is read by every PCL tool.
    out << writer.generateHeaderBinary(blob, origin, orientation) << "DATA binary\n";
  } else if (writer.writeBinaryCompressed(out, blob, origin, orientation) != 0) {
    return false;
  }
  out.close();
  return static_cast<bool>(out);
}

}  // namespace

void writeCloud(const SensorCloud& cloud, const std::filesystem::path& path,
                const ProgressCallback& progress) {
  const std::string ext = lowerExtension(path);
  if (ext != ".pcd" && ext != ".ply")
    throw Error("unknown point cloud file extension '" + path.extension().string() +
                    "'; allowed: .pcd, .ply",
                Location{path.string(), std::nullopt, {}});
  const pcl::PCLPointCloud2 blob = toPointCloud2(cloud, progress);
  writeAtomically(path, [&](const std::filesystem::path& tmp) {
    return ext == ".pcd" ? writePcd(tmp, blob) : writePly(tmp, blob, progress);
  });
}

}  // namespace cellmap
