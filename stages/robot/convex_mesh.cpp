#include "stages/robot/convex_mesh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "pipeline/io/mesh.hpp"

namespace cellmap::robot {

std::string makeOutwardConvex(collision::ConvexHull& hull, double tolerance) {
  if (hull.triangles.size() < 4) return "has fewer than 4 triangles";
  // Closed: every edge is shared by exactly two triangles.
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : hull.triangles)
    for (int e = 0; e < 3; ++e) {
      const int a = t[e], b = t[(e + 1) % 3];
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
  for (const auto& [edge, count] : edges)
    if (count != 2) {
      std::ostringstream why;
      why << "is not closed: an edge is shared by " << count << " triangle"
          << (count == 1 ? "" : "s") << " instead of 2";
      return why.str();
    }
  // Convex: every vertex on one side of every face; that side tells which way the face points.
  for (auto& t : hull.triangles) {
    const Eigen::Vector3d& a = hull.vertices[t[0]];
    const Eigen::Vector3d normal = (hull.vertices[t[1]] - a).cross(hull.vertices[t[2]] - a);
    if (normal.norm() <= 1e-12 * tolerance * tolerance) continue;  // a sliver: no plane
    const Eigen::Vector3d n = normal.normalized();
    double above = 0.0, below = 0.0;
    for (const auto& v : hull.vertices) {
      const double d = n.dot(v - a);
      above = std::max(above, d);
      below = std::min(below, d);
    }
    if (above > tolerance && below < -tolerance) {
      std::ostringstream why;
      why << "is not convex: vertices lie " << std::min(above, -below)
          << " on both sides of a face's plane (tolerance " << tolerance
          << "); split it into convex parts or give its convex hull";
      return why.str();
    }
    if (above > tolerance) std::swap(t[1], t[2]);  // wound inward
  }
  return {};
}

collision::ConvexHull readConvexMesh(const std::filesystem::path& file,
                                     const Eigen::Vector3d& scale) {
  const Location at{file.string(), std::nullopt, {}};
  if (!(scale.allFinite() && (scale.array() != 0.0).all()))
    throw InputError("the mesh's scale must be finite and non-zero on every axis, got " +
                         std::to_string(scale.x()) + " " + std::to_string(scale.y()) + " " +
                         std::to_string(scale.z()),
                     at);
  const io::Mesh mesh = io::readMesh(file);
  // Making the hull outward is quadratic in its size: a collision hull is a few hundred faces.
  if (mesh.triangles.size() > kMaxConvexTriangles)
    throw InputError("has " + std::to_string(mesh.triangles.size()) +
                         " triangles; a convex collision mesh may have at most " +
                         std::to_string(kMaxConvexTriangles) + " (simplify it or give its hull)",
                     at);
  // STL repeats a vertex for every triangle: one index per position (in float, as the file
  // holds it), so that shared edges are shared.
  collision::ConvexHull hull;
  std::map<std::array<float, 3>, int> index_of;
  std::vector<int> joined(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d& p = mesh.vertices[i];
    const auto [it, added] =
        index_of.emplace(std::array<float, 3>{static_cast<float>(p.x()), static_cast<float>(p.y()),
                                              static_cast<float>(p.z())},
                         static_cast<int>(index_of.size()));
    if (added) hull.vertices.push_back(p.cwiseProduct(scale));
    joined[i] = it->second;
  }
  for (const Eigen::Vector3i& t : mesh.triangles)
    hull.triangles.push_back({joined[t[0]], joined[t[1]], joined[t[2]]});
  if (hull.triangles.empty()) throw InputError("the mesh has no triangles", at);
  Eigen::Vector3d lo = hull.vertices.front(), hi = lo;
  for (const auto& v : hull.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const std::string why = makeOutwardConvex(hull, 1e-4 * (hi - lo).norm());
  if (!why.empty()) throw InputError("the collision mesh " + why, at);
  // Closed and outward, it encloses its volume; a flat or line-like one encloses none and would
  // collide as nothing.
  double volume = 0.0;
  for (const auto& t : hull.triangles)
    volume +=
        (hull.vertices[t[0]] - lo).dot((hull.vertices[t[1]] - lo).cross(hull.vertices[t[2]] - lo)) /
        6.0;
  const double extent = (hi - lo).maxCoeff();
  if (!(std::abs(volume) > 1e-9 * extent * extent * extent))
    throw InputError(
        "the collision mesh encloses no volume (its vertices lie on a plane or a line)", at);
  return hull;
}

collision::ConvexHull cylinderPrism(double radius, double length, int sides) {
  // Vertices on the circle of radius r / cos(pi / n): the faces then touch the cylinder.
  const double kPi = 3.14159265358979323846;
  const double r = radius / std::cos(kPi / sides);
  collision::ConvexHull hull;
  for (const double z : {-0.5 * length, 0.5 * length})
    for (int i = 0; i < sides; ++i) {
      const double a = 2.0 * kPi * i / sides;
      hull.vertices.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  const int top = sides;
  for (int i = 0; i < sides; ++i) {
    const int j = (i + 1) % sides;
    hull.triangles.push_back({i, j, top + j});  // side faces, counter-clockwise from outside
    hull.triangles.push_back({i, top + j, top + i});
  }
  for (int i = 1; i + 1 < sides; ++i) {
    hull.triangles.push_back({0, i + 1, i});                // bottom, seen from below
    hull.triangles.push_back({top, top + i, top + i + 1});  // top, seen from above
  }
  return hull;
}

}  // namespace cellmap::robot
