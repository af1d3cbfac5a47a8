#pragma once
/// FCL 0.7 as the reference engine: our shapes as fcl::Sphere / Capsule / Box / Convex against an
/// fcl::OcTree<double> over the same octomap::OcTree (the full-resolution map or a Multimap),
/// with the map's occupancy threshold and FCL's default narrow phase (libccd).
///
/// What FCL does with the tree (fcl/narrowphase/detail/traversal/octree/octree_solver-inl.h,
/// OcTreeShapeIntersectRecurse, without cost sources): it descends from the root box
/// [-2^15 res, 2^15 res]^3; a node without children collides iff its log-odds >= the occupancy
/// threshold (tree.getOccupancyThresLog()) and its box meets the shape (a box-OBB overlap, then
/// the narrow phase); an inner node is skipped when its log-odds is <= FCL's free threshold
/// (log-odds 0) or below the occupancy threshold ("uncertain"), else opened where its box
/// overlaps the shape's oriented bounding box. Absent children — unknown space — are looked at
/// only for cost sources: FCL never reports a collision with unknown space. For planning that must
/// avoid unscanned space use a Multimap built with `unknown: occupied`.
#include <fcl/fcl.h>
#include <octomap/OcTree.h>

#include <memory>

#include "stages/collision/shapes.hpp"

namespace cellmap::collision {

/// One of our shapes as an FCL collision object: the geometry is made once, setPose() moves it.
class FclShape {
 public:
  explicit FclShape(const Shape& shape);
  /// Places the shape: T_world_shape (the Shape's pose is where it starts).
  void setPose(const Eigen::Isometry3d& T_world_shape);
  [[nodiscard]] const fcl::CollisionObjectd& object() const { return *object_; }

 private:
  std::shared_ptr<fcl::CollisionGeometryd> geometry_;
  std::unique_ptr<fcl::CollisionObjectd> object_;
};

/// An fcl::OcTree over a tree we keep owning (it must outlive this object).
class FclOctree {
 public:
  explicit FclOctree(const octomap::OcTree& tree);
  /// FCL's verdict: fcl::collide() with one contact asked for (it stops at the first).
  [[nodiscard]] bool collides(const FclShape& shape) const;
  [[nodiscard]] bool collides(const Shape& shape) const { return collides(FclShape(shape)); }

 private:
  std::shared_ptr<fcl::OcTreed> octree_;
  std::unique_ptr<fcl::CollisionObjectd> object_;
};

}  // namespace cellmap::collision
