#include "tools/simulator/mesh.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/io/mesh.hpp"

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
  if (!(std::isfinite(scale) && scale > 0.0))
    throw InputError(
        "the mesh's scale must be a positive finite number, got " + std::to_string(scale),
        Location{path.string(), std::nullopt, {}});
  const io::Mesh in = io::readMesh(path);
  TriangleMesh mesh;
  mesh.vertices.reserve(in.vertices.size());
  for (const Eigen::Vector3d& p : in.vertices) {
    const Eigen::Vector3d v = scale * p;
    // The ray caster works in float: a vertex beyond float's range would be no vertex.
    if (!(v.cwiseAbs().maxCoeff() <= 1e30))
      throw InputError("a vertex scaled by " + std::to_string(scale) +
                           " is beyond the range the ray caster works in",
                       Location{path.string(), std::nullopt, {}});
    mesh.vertices.push_back(v.cast<float>());
  }
  mesh.triangles = in.triangles;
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
