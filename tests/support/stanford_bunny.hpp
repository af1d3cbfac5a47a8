#pragma once
/// Readers for the Stanford bunny scans in ../shared/data/stanford_bunny (tests and the
/// localization benchmark): the scans' vertices and their true poses from bun.conf. No GoogleTest
/// here, so that the benchmark can use them too.
#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/core/geometry.hpp"

namespace cellmap::stanford {

/// The x y z of every vertex of an ASCII PLY whose vertex element comes first, non-finite points
/// dropped (the Stanford scans are organized range grids).
inline std::vector<Eigen::Vector3d> readAsciiPlyVertices(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t count = 0;
  while (std::getline(in, line) && line.rfind("end_header", 0) != 0) {
    std::istringstream words(line);
    std::string a, b;
    words >> a >> b;
    if (a == "element" && b == "vertex") words >> count;
  }
  std::vector<Eigen::Vector3d> points;
  points.reserve(count);
  for (std::size_t i = 0; i < count && std::getline(in, line); ++i) {
    std::istringstream words(line);
    Eigen::Vector3d p;
    if (words >> p.x() >> p.y() >> p.z() && p.allFinite()) points.push_back(p);
  }
  return points;
}

/// The mesh's pose in the scan's frame (the scan is the world, the mesh the part), from bun.conf:
/// "bmesh <file> tx ty tz qx qy qz qw" with p_mesh = R(q)^T p_scan + t (PROVENANCE); nullopt if
/// the scan is not listed.
inline std::optional<Pose> bunnyTruth(const std::filesystem::path& conf, const std::string& scan) {
  std::ifstream in(conf);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string kind, file;
    Eigen::Vector3d t;
    Eigen::Vector4d q;
    if (words >> kind >> file >> t.x() >> t.y() >> t.z() >> q[0] >> q[1] >> q[2] >> q[3] &&
        kind == "bmesh" && file == scan) {
      Pose T_mesh_scan = Pose::Identity();
      T_mesh_scan.linear() = makePose(t, q).linear().transpose();
      T_mesh_scan.translation() = t;
      return T_mesh_scan.inverse();
    }
  }
  return std::nullopt;
}

}  // namespace cellmap::stanford
