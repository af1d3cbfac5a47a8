#pragma once
/// Collision shapes as values: what a robot link or tool is made of, and what the collision
/// queries (our octree engine, and FCL as the reference) take. Each shape lives in a local frame;
/// `Shape::pose` places it in its owner's frame (a link), and a query takes shapes already placed
/// in the map's frame (world). Lengths in m.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <variant>
#include <vector>

namespace cellmap::collision {

/// A ball about the origin.
struct Sphere {
  double radius = 0.0;
};

/// All points within `radius` of the segment from (0, 0, -length/2) to (0, 0, +length/2): the
/// local z axis, centred on the origin (FCL's convention).
struct Capsule {
  double radius = 0.0;
  double length = 0.0;
};

/// A box centred on the origin, `size` its full edge lengths along x, y, z.
struct Box {
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

/// A closed convex polyhedron: its vertices and outward-facing (counter-clockwise seen from
/// outside) triangles indexing them. Loaders check convexity; the queries rely on it.
struct ConvexHull {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

using Geometry = std::variant<Sphere, Capsule, Box, ConvexHull>;

/// One shape and where it sits in its owner's frame.
struct Shape {
  Geometry geometry;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

}  // namespace cellmap::collision
