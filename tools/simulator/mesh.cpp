#include "tools/simulator/mesh.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <cstdint>
#include <cstring>
#include <fstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"

namespace cellmap::sim {

void TriangleMesh::append(const TriangleMesh& other, const Pose& T_this_other) {
  const int offset = static_cast<int>(vertices.size());
  const Eigen::Isometry3f T = T_this_other.cast<float>();
  for (const auto& v : other.vertices) vertices.push_back(T * v);
  for (const auto& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> TriangleMesh::bounds() const {
  if (vertices.empty()) return {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  Eigen::Vector3f lo = vertices.front(), hi = vertices.front();
  for (const auto& v : vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return {lo.cast<double>(), hi.cast<double>()};
}

double TriangleMesh::area() const {
  double sum = 0.0;
  for (const auto& t : triangles) {
    const Eigen::Vector3d a = vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = vertices[t[2]].cast<double>();
    sum += 0.5 * (b - a).cross(c - a).norm();
  }
  return sum;
}

TriangleMesh loadMesh(const std::filesystem::path& path, double scale) {
  const Location at{path.string(), std::nullopt, {}};
  if (!std::filesystem::is_regular_file(path)) throw InputError("mesh file does not exist", at);
  Assimp::Importer importer;
  // Flatten the node hierarchy into the vertices, so every format ends up in one frame.
  const aiScene* scene =
      importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_PreTransformVertices |
                                           aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr)
    throw InputError(std::string("cannot read the mesh: ") + importer.GetErrorString(), at);
  TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* in = scene->mMeshes[m];
    const int offset = static_cast<int>(mesh.vertices.size());
    for (unsigned v = 0; v < in->mNumVertices; ++v) {
      const aiVector3D& p = in->mVertices[v];
      mesh.vertices.emplace_back(static_cast<float>(p.x * scale), static_cast<float>(p.y * scale),
                                 static_cast<float>(p.z * scale));
    }
    for (unsigned f = 0; f < in->mNumFaces; ++f) {
      const aiFace& face = in->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left over by SortByPType
      mesh.triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]),
                                  offset + static_cast<int>(face.mIndices[1]),
                                  offset + static_cast<int>(face.mIndices[2]));
    }
  }
  if (mesh.empty()) throw InputError("the mesh has no triangles", at);
  return mesh;
}

namespace {

void put(std::string& out, float v) {
  char bytes[4];
  std::memcpy(bytes, &v, 4);
  out.append(bytes, 4);
}

}  // namespace

void writeStl(const std::filesystem::path& path, const TriangleMesh& mesh) {
  static_assert(sizeof(float) == 4, "binary STL needs 32-bit floats");
  std::string out(80, '\0');
  const std::string header = "cellmap simulator mesh (m)";
  out.replace(0, header.size(), header);
  const auto count = static_cast<std::uint32_t>(mesh.triangles.size());
  // STL is little-endian; so are the machines this project targets.
  out.append(reinterpret_cast<const char*>(&count), 4);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f& a = mesh.vertices[t[0]];
    const Eigen::Vector3f& b = mesh.vertices[t[1]];
    const Eigen::Vector3f& c = mesh.vertices[t[2]];
    Eigen::Vector3f n = (b - a).cross(c - a);
    if (n.norm() > 0) n.normalize();
    const Eigen::Vector3f* facet[4] = {&n, &a, &b, &c};
    for (const Eigen::Vector3f* v : facet)
      for (int i = 0; i < 3; ++i) put(out, (*v)[i]);
    out.append(2, '\0');
  }
  writeAtomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream file(tmp, std::ios::binary);
    file.write(out.data(), static_cast<std::streamsize>(out.size()));
    file.close();
    return static_cast<bool>(file);
  });
}

}  // namespace cellmap::sim
