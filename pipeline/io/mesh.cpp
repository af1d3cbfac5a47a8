#include "pipeline/io/mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>

#include "pipeline/core/error.hpp"
#include "pipeline/io/file_bytes.hpp"
#include "pipeline/io/obj.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/stl.hpp"

namespace cellmap::io {

namespace {

std::string lowerExtension(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

void refuseOtherFormats(const std::string& file) {
  const std::string ext = lowerExtension(file);
  if (ext != ".stl" && ext != ".ply" && ext != ".obj")
    throw InputError(
        "cellmap reads meshes as " + std::string(meshFormats()) + ", not " +
            (ext.empty() ? std::string("a file without an extension") : "'" + ext + "'") +
            ": convert the mesh to one of them",
        Location{file, {}, {}});
}

}  // namespace

const char* meshFormats() { return "STL (.stl), PLY (.ply) or OBJ (.obj)"; }

Mesh parseMesh(std::string_view bytes, const std::string& file) {
  refuseOtherFormats(file);
  const std::string ext = lowerExtension(file);
  Mesh mesh = ext == ".stl"   ? parseStl(bytes, file)
              : ext == ".ply" ? parsePlyMesh(bytes, file)
                              : parseObj(bytes, file);
  const Location at{file, {}, {}};
  if (mesh.triangles.empty()) throw InputError("the mesh holds no triangles", at);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    if (!(mesh.vertices[i].cwiseAbs().maxCoeff() <= kMaxCoordinate))
      throw InputError("vertex " + std::to_string(i) + " has a coordinate of magnitude " +
                           std::to_string(mesh.vertices[i].cwiseAbs().maxCoeff()) +
                           ", beyond the 1e12 cellmap reads",
                       at);
  // A mesh whose every triangle is a point or a line has no surface to sample, close, collide
  // with or cast rays at.
  const bool has_area =
      std::any_of(mesh.triangles.begin(), mesh.triangles.end(), [&](const Eigen::Vector3i& t) {
        const Eigen::Vector3d& a = mesh.vertices[t[0]];
        return (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).squaredNorm() > 0.0;
      });
  if (!has_area)
    throw InputError("the mesh is degenerate: none of its " +
                         std::to_string(mesh.triangles.size()) +
                         " triangles has an area (their corners coincide or lie on a line)",
                     at);
  return mesh;
}

Mesh readMesh(const std::filesystem::path& file) {
  // The extension first: a file of another format is not even read.
  refuseOtherFormats(file.string());
  return parseMesh(readFileBytes(file, "mesh file", kMaxFileBytes), file.string());
}

}  // namespace cellmap::io
