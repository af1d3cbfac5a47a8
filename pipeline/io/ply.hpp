#pragma once
/// PLY (ascii, binary_little_endian, binary_big_endian 1.0), read by cellmap itself: any elements
/// and properties, the ones not needed skipped; `vertex` x y z of any scalar type; `face` lists
/// (`vertex_indices` or `vertex_index`) of any count and integer index type, with any properties
/// before or after the list. Every declared count is checked against the bytes after the header
/// before anything is allocated from it, every list count against the bytes left, every index
/// against the vertices, every coordinate for being finite; one message names the file (and the
/// line, for ascii) and what was expected.
#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/io/mesh.hpp"

namespace cellmap::io {

/// A PLY file's vertices as a point cloud, as the file holds them: what a NaN or an infinite
/// coordinate means is for the caller to say (readPointFile: NaN is no return, infinity refused).
struct PlyCloud {
  std::vector<Eigen::Vector3d> points;  ///< every vertex's x y z
  /// Every vertex's sensor origin where the element has vp_x vp_y vp_z (as export.cloud writes
  /// them); empty otherwise.
  std::vector<Eigen::Vector3d> origins;
  /// Every vertex's value of the extra scalar property asked for (e.g. a time), where the
  /// element has it; empty otherwise.
  std::vector<double> extra;
  std::vector<std::string> vertex_properties;  ///< the vertex element's property names, in order
};

/// The vertices of a PLY file (its faces and other elements, if any, are read and skipped).
/// Throws InputError naming the file (and the line, for ascii) for everything readMesh() refuses
/// in a PLY, and if it has no element vertex. `extra_property` names one more vertex property to
/// read (PlyCloud::extra).
[[nodiscard]] PlyCloud readPlyCloud(const std::filesystem::path& file,
                                    const std::string& extra_property = {});
[[nodiscard]] PlyCloud parsePlyCloud(std::string_view bytes, const std::string& file,
                                     const std::string& extra_property = {});

/// A PLY file's vertices and faces as a mesh (io::parseMesh() for .ply).
[[nodiscard]] Mesh parsePlyMesh(std::string_view bytes, const std::string& file);

}  // namespace cellmap::io
