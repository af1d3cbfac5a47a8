#pragma once
/// Our collision queries against an octree: convex shapes (spheres, capsules, boxes, convex hulls)
/// placed in the map's frame against a plain octomap::OcTree — the full-resolution map or a
/// Multimap — with early exit, and the clearance (distance to the nearest occupied voxel).
///
/// What counts as an obstacle, exactly as FCL 0.7's fcl::OcTree decides it (tested against FCL on
/// every map): a node without children is an obstacle iff its log-odds >= the tree's occupancy
/// threshold (octomap's isNodeOccupied); an inner node is opened iff its log-odds is > 0 (FCL's
/// fixed free threshold, probability 0.5) and >= the occupancy threshold. Inner nodes hold the
/// maximum of their children (OctoMap after updateInnerOccupancy(), every Multimap), so with the
/// default threshold 0.5 nothing occupied is skipped. (With a threshold below 0.5, FCL — and so
/// this engine — never opens inner nodes whose maximum lies in [threshold, 0]; the occupied leaves
/// under them are missed. cellmap's maps use 0.5.)
///
/// Unknown space (no node) is free, as in FCL, which never collides with it. A planner that must
/// not enter unscanned space queries a Multimap built with `unknown: occupied`, whose cut leaves
/// over unknown space are occupied.
#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "stages/collision/shapes.hpp"

namespace cellmap::collision {

/// The contact tolerance: a shape whose distance to an obstacle voxel is at most this collides
/// (the collider tests each voxel's cube grown by it on every side, so a shape up to sqrt(3)
/// times as far, beside a corner, collides too). A touching shape is never reported free because
/// of rounding: the exact tests run well inside the tolerance (rounding of world coordinates of a
/// few metres is about 1e-15 m), so cellmap is never less conservative than FCL at contact, where
/// FCL's own verdict flips with rounding (and for capsules, with penetrations up to about 1e-9 m).
inline constexpr double kContactToleranceM = 1e-9;

/// A node's cube: centre, edge length, octree depth.
struct Voxel {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double size_m = 0.0;
  int depth = 0;
};

/// The verdict of one query.
struct CollisionResult {
  bool collides = false;
  int shape_index = -1;          ///< the shape that hit the first obstacle found (-1: none)
  Voxel voxel;                   ///< that obstacle (the first found, not the deepest or nearest)
  std::size_t boxes_tested = 0;  ///< node cubes tested against a shape (bounding and exact tests)
};

/// The distance from a shape to the nearest obstacle voxel's cube (0 when they touch).
struct ClearanceResult {
  bool found = false;  ///< an obstacle lies within the max distance asked for
  double distance_m = std::numeric_limits<double>::infinity();  ///< when found
  Voxel voxel;                   ///< the nearest obstacle, when found
  std::size_t boxes_tested = 0;  ///< node cubes whose distance was computed
};

struct PreparedGeometry;

/// A capsule (segment and radius) bounding or inscribed in a polytope.
struct SegmentBall {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
};

/// A shape placed in the world with what the cube tests need: its axis-aligned bounding box and,
/// per kind, the segment (sphere, capsule), the pose and half sizes (box), or the pose with a
/// bounding and an inscribed capsule (convex hull: the cubes between the two are decided by GJK
/// in the hull's own frame, the rare undecided ones by the separating axis test on the world
/// vertices, which are made on first need). So a PlacedShape belongs to one thread at a time.
struct PlacedShape {
  enum class Kind { Segment, Box, Polytope };
  Kind kind = Kind::Segment;
  Eigen::Vector3d aabb_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d aabb_max = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  ///< Segment: from a to b (a == b for a sphere)
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius_m = 0.0;  ///< Segment: radius
  /// Box, Polytope: the shape's pose in the world.
  Eigen::Matrix3d R_world_shape = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_world_shape = Eigen::Vector3d::Zero();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();  ///< Box: half edge lengths
  SegmentBall outer, inner;  ///< Polytope: bounding and inscribed capsules, in the world
  /// Polytope: its vertices, normals and edges (place() keeps a pointer: the prepared geometry
  /// must outlive the placed shape, unless `owned` holds it).
  const PreparedGeometry* prepared = nullptr;
  std::shared_ptr<const PreparedGeometry> owned;
  /// Polytope, made on the first separating axis test: the world vertices; the separating axes
  /// beside the world axes (those are the bounding box test) — the face normals and the edge
  /// directions crossed with the world axes, one column each, not normalized —, their absolute
  /// values, and the shape's interval on each (each made when its axis is first tested).
  mutable bool axes_ready = false;
  mutable Eigen::Matrix3Xd vertices;
  mutable Eigen::Vector3d vertex_min = Eigen::Vector3d::Zero();  ///< their bounding box
  mutable Eigen::Vector3d vertex_max = Eigen::Vector3d::Zero();
  mutable Eigen::Matrix3Xd axes;
  mutable Eigen::Matrix3Xd abs_axes;
  mutable Eigen::VectorXd axis_min, axis_max;
};

/// A geometry with what placing it needs, computed once (for a hull: its distinct face normals
/// and edge directions, its bounding box, and a bounding and an inscribed capsule about its
/// principal axis): prepare a robot link once, place it for every query.
struct PreparedGeometry {
  Geometry geometry;
  std::vector<Eigen::Vector3d> vertices;  ///< box corners or hull vertices, shape frame
  Eigen::Matrix3Xd vertex_matrix;         ///< hull: the same, one column each
  std::vector<Eigen::Vector3d> normals;   ///< distinct face normal directions, shape frame
  std::vector<Eigen::Vector3d> edges;     ///< distinct edge directions, shape frame
  Eigen::Vector3d box_center = Eigen::Vector3d::Zero();  ///< hull: its bounding box, shape frame
  Eigen::Vector3d box_half = Eigen::Vector3d::Zero();
  SegmentBall outer, inner;  ///< hull: bounding and inscribed capsules, shape frame
};

/// A hull's triangles must bound a convex polyhedron (shapes.hpp: loaders check it); degenerate
/// faces and edges are skipped.
[[nodiscard]] PreparedGeometry prepare(const Geometry& geometry);

/// Places a prepared geometry at T_world_shape.
[[nodiscard]] PlacedShape place(const PreparedGeometry& geometry,
                                const Eigen::Isometry3d& T_world_shape);
/// prepare() and place() in one (its pose is T_world_shape).
[[nodiscard]] PlacedShape place(const Shape& shape);

/// Whether the placed shape and the closed cube [min, max] share a point (exact: segment-box
/// distance for spheres and capsules, the separating axis test for boxes, and for hulls the
/// capsules, GJK with certificates, and the separating axis test where GJK is undecided).
[[nodiscard]] bool intersectsCube(const PlacedShape& shape, const Eigen::Vector3d& min,
                                  const Eigen::Vector3d& max);
/// The separating axis test alone, for a hull or a box placed as a hull (the reference in the
/// tests; intersectsCube's last resort for hulls).
[[nodiscard]] bool intersectsCubeBySeparatingAxes(const PlacedShape& polytope,
                                                  const Eigen::Vector3d& min,
                                                  const Eigen::Vector3d& max);

/// The collision engine over one tree, built once and queried many times (const, so threads may
/// share it). The tree must outlive the collider and not change while it is used.
class OctreeCollider {
 public:
  explicit OctreeCollider(const octomap::OcTree& tree);

  /// Whether the shape (placed in the map's frame) touches an obstacle, or comes within
  /// kContactToleranceM of one; stops at the first.
  [[nodiscard]] CollisionResult collides(const Shape& shape) const;
  /// Whether any of the shapes (one robot state) touches an obstacle. The descent is shared from
  /// the root down to the deepest node whose cube holds every shape's bounding box; from there
  /// each shape descends on its own, in the order given (list the likeliest to collide first,
  /// e.g. the tool), and the query stops at the first obstacle. (Descending with all shapes at
  /// once, each node tested against every shape its parent passed, tested 1.5-3x more boxes on
  /// the benchmark's arm states.)
  [[nodiscard]] CollisionResult collides(const std::vector<Shape>& shapes) const;
  /// The same for shapes placed already (place() once, query many maps).
  [[nodiscard]] CollisionResult collides(const std::vector<PlacedShape>& shapes) const;

  /// Distance from the shape to the nearest obstacle, by branch and bound (children in order of
  /// a lower bound of their distance, subtrees farther than the best so far skipped): exact for
  /// spheres and capsules, for boxes and hulls GJK's lower bound within 1e-9 m of the exact
  /// distance. Only obstacles within max_distance_m count; a smaller max stops earlier. A
  /// distance at or below kContactToleranceM is reported only for a shape that collides().
  [[nodiscard]] ClearanceResult clearance(
      const Shape& shape, double max_distance_m = std::numeric_limits<double>::infinity()) const;

  /// The same for a shape placed already (prepare() once per robot, place() per state).
  [[nodiscard]] ClearanceResult clearance(
      const PlacedShape& shape,
      double max_distance_m = std::numeric_limits<double>::infinity()) const;

  [[nodiscard]] const octomap::OcTree& tree() const { return tree_; }

 private:
  struct Descent;
  [[nodiscard]] bool opened(const octomap::OcTreeNode* node, bool leaf) const;
  void boundObstacles(const octomap::OcTreeNode* node, const Eigen::Vector3d& min,
                      const Eigen::Vector3d& max, int depth, int max_depth);
  bool descend(Descent& d, const octomap::OcTreeNode* node, const Eigen::Vector3d& min,
               const Eigen::Vector3d& max, int depth, std::uint64_t active) const;
  void nearest(ClearanceResult& r, const PlacedShape& s, const octomap::OcTreeNode* node,
               const Eigen::Vector3d& min, const Eigen::Vector3d& max, int depth,
               double lower_bound_m) const;

  const octomap::OcTree& tree_;
  float occupied_log_odds_;  ///< the tree's occupancy threshold
  float free_log_odds_;      ///< FCL's free threshold (log-odds 0)
  double root_half_m_;       ///< the root cube is [-root_half, root_half]^3 (FCL's root box)
  /// A box around every obstacle (empty when there is none): shapes outside it are free at once.
  Eigen::Vector3d obstacles_min_, obstacles_max_;
};

}  // namespace cellmap::collision
