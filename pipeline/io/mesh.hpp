#pragma once
/// Triangle meshes from files, read by cellmap itself: binary and ASCII STL, PLY (ASCII, binary
/// little- and big-endian) and OBJ. Every command that reads a mesh — localization's part
/// (`loadModel`), `render --model`, `localize`, a robot's convex collision meshes, the
/// simulator's scene meshes — comes through readMesh(), so a hostile file is refused once, in one
/// place, before anything is allocated from what it declares. No other format is read: a mesh
/// library that cannot be made safe on hostile input is never handed a user's file.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace cellmap::io {

/// The largest mesh or PLY file read (1 GiB: a binary STL of 21 million triangles). The file is
/// read whole; larger ones are refused before they are.
inline constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{1} << 30;
/// The most vertices (or cloud points) and triangles a file may hold (2^25, 33.5 million; an STL,
/// three vertices per triangle, then holds at most 11 million triangles): at 24 bytes a vertex
/// and 12 a triangle, what a file declares stays within a few GB however it is packed.
inline constexpr std::size_t kMaxVertices = std::size_t{1} << 25;
inline constexpr std::size_t kMaxTriangles = std::size_t{1} << 25;

/// The largest coordinate magnitude read (1e12, in the file's units): beyond any cell in m or mm,
/// and small enough that areas and volumes computed from it stay finite.
inline constexpr double kMaxCoordinate = 1e12;

/// A triangle mesh as its file holds it: positions in the file's units, each triangle three
/// indices into `vertices` in the file's winding. STL has no shared vertices: every triangle
/// has its own three (as Assimp read them). Polygons (PLY, OBJ) are fanned from their first
/// corner; faces of fewer than three corners (points, lines) hold no triangle.
struct Mesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

/// The mesh in `file`, chosen by its extension (.stl, .ply, .obj, any case). Throws InputError
/// naming the file (and the line, for text) if it is missing, of another extension (saying which
/// are read), larger than kMaxFileBytes, malformed, declares more than it holds, indexes a vertex
/// it does not have, holds a coordinate that is not finite or beyond kMaxCoordinate, holds no
/// triangle, or is degenerate (no triangle has an area: all corners coincide or lie on a line).
[[nodiscard]] Mesh readMesh(const std::filesystem::path& file);

/// The same from bytes already read; `file` is the name messages give, its extension chooses
/// the format.
[[nodiscard]] Mesh parseMesh(std::string_view bytes, const std::string& file);

/// "STL (.stl), PLY (.ply) and OBJ (.obj)", for messages.
[[nodiscard]] const char* meshFormats();

}  // namespace cellmap::io
