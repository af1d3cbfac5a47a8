#pragma once
/// Whether a convex polytope (its vertices) and an oriented box share a point, by GJK on their
/// Minkowski difference with a certificate for each answer: a separating direction whose gap is
/// wider than the tolerance, or a tetrahedron of difference points holding the origin with every
/// barycentric weight above the tolerance (so the weighted polytope and box points coincide). Near
/// touching, where neither certificate is robust to rounding, the answer is Undecided and the
/// caller decides exactly (the separating axis test). Cost per iteration: one pass over the
/// vertices; no placement of the vertices in the world.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cellmap::collision {

enum class Overlap { Disjoint, Intersecting, Undecided };

/// The box: centre, edge directions (unit columns) and half edge lengths, in the polytope's frame.
struct OrientedBoxInFrame {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

/// `vertices`: one column each (at least one). `tolerance_m`: the gap or depth below which the
/// answer is Undecided (lengths in the vertices' units).
[[nodiscard]] Overlap gjkOverlap(const Eigen::Matrix3Xd& vertices, const OrientedBoxInFrame& box,
                                 double tolerance_m = 1e-9);

/// The distance between the polytope and the box, from below: within `tolerance_m` of the exact
/// distance, never above it (the best separating plane's gap found); 0 when they touch or
/// overlap.
[[nodiscard]] double gjkDistance(const Eigen::Matrix3Xd& vertices, const OrientedBoxInFrame& box,
                                 double tolerance_m = 1e-9);

}  // namespace cellmap::collision
