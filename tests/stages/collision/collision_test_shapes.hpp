#pragma once
/// Random collision shapes for the collision tests and the collision benchmark: all four kinds,
/// random sizes and orientations, placed near given points (occupied voxels, a path).
#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <random>
#include <vector>

#include "stages/collision/shapes.hpp"

namespace cellmap::collision::test {

enum class Kinds { All, CapsulesAndHulls };

/// A convex hull of about `size_m` across: a scaled icosahedron or an n-gon prism (3..10 sides),
/// in its own frame, triangles counter-clockwise seen from outside.
[[nodiscard]] ConvexHull randomHull(std::mt19937& rng, double size_m);

/// A shape of a random kind (sphere, capsule, box, hull; or capsule and hull only) about `size_m`
/// across (0.3..1.5 x), randomly oriented, centred at `center`.
[[nodiscard]] Shape randomShape(std::mt19937& rng, const Eigen::Vector3d& center, double size_m,
                                Kinds kinds = Kinds::All);

/// The centres of the occupied leaves of a tree.
[[nodiscard]] std::vector<Eigen::Vector3d> occupiedCenters(const octomap::OcTree& tree);

/// `n` shapes, each centred within `spread_m` of a random one of `anchors`.
[[nodiscard]] std::vector<Shape> shapesNear(std::mt19937& rng,
                                            const std::vector<Eigen::Vector3d>& anchors,
                                            std::size_t n, double size_m, double spread_m,
                                            Kinds kinds = Kinds::All);

/// `n` shapes lying wholly inside the capsule of `radius_m` about the segment [a, b] (each
/// centred on a random point of the segment, moved by at most the room its bounding ball leaves).
[[nodiscard]] std::vector<Shape> shapesInsideCapsule(std::mt19937& rng, const Eigen::Vector3d& a,
                                                     const Eigen::Vector3d& b, double radius_m,
                                                     std::size_t n, double size_m,
                                                     Kinds kinds = Kinds::All);

/// The radius of a ball about the shape's origin that holds the shape.
[[nodiscard]] double boundingRadius(const Shape& shape);

}  // namespace cellmap::collision::test
