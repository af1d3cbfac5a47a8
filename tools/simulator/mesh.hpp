#pragma once
/// Triangle meshes for the simulator: an indexed triangle list, read by cellmap's mesh reader
/// (STL, PLY, OBJ: pipeline/io/mesh.hpp) and written as binary STL.
#include <Eigen/Core>
#include <filesystem>
#include <vector>

#include "pipeline/core/error.hpp"
#include "pipeline/core/geometry.hpp"

namespace cellmap::sim {

/// An indexed triangle mesh. Triangles are counter-clockwise seen from outside (the normal
/// (v1 - v0) x (v2 - v0) points out of the solid); the ray caster does not rely on it, but STL
/// readers and surface samplers do.
struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;   ///< in the mesh's own frame
  std::vector<Eigen::Vector3i> triangles;  ///< indices into vertices

  [[nodiscard]] bool empty() const { return triangles.empty(); }
  /// Appends another mesh, its vertices moved by T_this_other.
  void append(const TriangleMesh& other, const Pose& T_this_other = Pose::Identity());
  /// Axis-aligned bounds of the vertices (min, max); both zero for an empty mesh.
  [[nodiscard]] std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds() const;
  /// Total surface area (m² for a mesh in metres).
  [[nodiscard]] double area() const;
};

/// Reads a mesh file (io::readMesh) and scales its vertices by `scale` (0.001 for a mesh in mm).
/// Throws InputError naming the file if it is missing, unreadable, holds no triangles or is
/// degenerate (what io::readMesh refuses), or if scale is not a positive finite number.
[[nodiscard]] TriangleMesh loadMesh(const std::filesystem::path& path, double scale = 1.0);

/// Writes a binary STL atomically (pipeline/atomic_file.hpp); facet normals from the winding.
void writeStl(const std::filesystem::path& path, const TriangleMesh& mesh);

}  // namespace cellmap::sim
