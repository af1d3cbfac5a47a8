#pragma once
/// The small files of the mesh and PLY-cloud cases (cases_mesh.cpp, cases_ply_cloud.cpp): a good
/// scan and pose to run a command up to the file under test, and the hostile PLYs of issue 13.
#include <cstdint>
#include <cstring>
#include <string>

#include "tests/pipeline/io/mesh_test_files.hpp"

namespace cellmap::test::mesh_inputs {

/// A good scan: a 20 x 20 grid on z = 0.05 m, every 5 mm.
inline std::string scanPly() {
  std::string out =
      "ply\nformat ascii 1.0\nelement vertex 400\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
      out +=
          std::to_string(-0.05 + 0.005 * i) + " " + std::to_string(-0.05 + 0.005 * j) + " 0.05\n";
  return out;
}

/// A part at the world's origin (as --initial, --nominal or --pose).
inline const char* const kPose = "T_world_part: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n";

/// The head of an ascii PLY of three float vertices x y z (lines 1-6), without end_header.
inline std::string plyHead(std::size_t vertices = 3) {
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\n";
}

/// PCL aborts on it (issue 13, class 3): x declared as a list (its header line 4).
inline std::string listXPly() {
  return "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uint float x\nproperty float y\n"
         "property float z\nend_header\n3 1 2 3 0 0\n";
}

/// A binary PLY that declares 4e9 vertices and holds three (issue 13, class 5).
inline std::string claims4e9VerticesPly() {
  std::string out =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  out += std::string(36, '\0');
  return out;
}

/// The cube as a binary PLY cut in the middle of its vertices.
inline std::string truncatedBinaryPly() {
  PlyLayout l;
  l.format = "binary_little_endian";
  const std::string whole = cubePly(l);
  return whole.substr(0, whole.find("end_header\n") + 11 + 50);
}

/// The cube's 12 triangles times `scale`.
inline std::vector<std::array<Eigen::Vector3d, 3>> cubeTimes(double scale) {
  auto triangles = cubeTriangles();
  for (auto& t : triangles)
    for (auto& v : t) v *= scale;
  return triangles;
}

/// A binary STL whose count says one triangle more than it holds.
inline std::string stlCountTooLarge() {
  std::string stl = binaryStl(cubeTriangles());
  const std::uint32_t n = 13;
  std::memcpy(stl.data() + 80, &n, 4);
  return stl;
}

}  // namespace cellmap::test::mesh_inputs
