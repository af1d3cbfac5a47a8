#pragma once
/// Convex collision geometry from meshes and URDF cylinders.
#include <cstddef>
#include <filesystem>
#include <string>

#include "stages/collision/shapes.hpp"

namespace cellmap::robot {

/// The most triangles a convex collision mesh may have (making it outward is quadratic).
inline constexpr std::size_t kMaxConvexTriangles = 20000;

/// Reads a mesh file (STL, PLY or OBJ, through io::readMesh) as a convex hull, its vertices
/// multiplied by `scale` per axis. The mesh must be a closed convex polyhedron: every vertex on
/// the inner side of every face's plane within 1e-4 of its size; faces are turned outward where
/// the file winds them inward. Throws InputError naming the file if it is missing, unreadable
/// (what io::readMesh refuses), open, not convex (saying by how much) or enclosing no volume, or
/// if a scale is not finite and non-zero, so that a link is never checked against a hull smaller
/// or larger than its mesh, or if it has more than kMaxConvexTriangles triangles.
[[nodiscard]] collision::ConvexHull readConvexMesh(
    const std::filesystem::path& file, const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

/// Why `hull` is not a closed convex polyhedron (empty if it is), after turning its triangles
/// outward; `tolerance` in its length unit.
[[nodiscard]] std::string makeOutwardConvex(collision::ConvexHull& hull, double tolerance);

/// A prism with `sides` faces around the local z axis that contains the cylinder of `radius`
/// and `length` centred on the origin (its faces touch the cylinder): URDF's <cylinder>, kept
/// conservative for collision checks.
[[nodiscard]] collision::ConvexHull cylinderPrism(double radius, double length, int sides = 24);

}  // namespace cellmap::robot
