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
///
/// Two ways to ask FCL about a robot state (several shapes):
///   per shape    fcl::collide(octree, shape) for each shape until one collides: one descent from
///                the root per shape.
///   broadphase   the shapes in an fcl::DynamicAABBTreeCollisionManagerd (an AABB tree over
///                their world AABBs, refitted per state) and one manager.collide(octree) with
///                octree_as_geometry_collide = false (fcl/broadphase/
///                broadphase_dynamic_AABB_tree-inl.h, collisionRecurse_): FCL walks the octree
///                against the AABB tree once, opens an octree node only where its box overlaps
///                the AABB of some shape, and hands each (shape, octree cell) pair whose AABBs
///                overlap to a callback. FCL hands over absent children (unknown space, as boxes
///                of "uncertain" occupancy) and leaves below the occupancy threshold too; the
///                callback here drops every cell that is not occupied (as the per-shape descent
///                does), runs fcl::collide(cell box, shape) — the narrow phase call of the
///                per-shape descent, same order — and stops the walk at the first contact.
///   Both give the same verdict. Per shape is the faster way on our maps, so it is the FCL engine
///   (tools/bench/collision/RESULTS.md: the broadphase is 20-50x slower on the full 3.2 mm map,
///   about 3x on Multimap 1: it bounds each rotated shape by the cube around its bounding sphere
///   and calls back for every leaf in that cube and every absent child, each a newly allocated
///   box).
#include <fcl/fcl.h>
#include <octomap/OcTree.h>

#include <memory>
#include <vector>

#include "stages/collision/shapes.hpp"

namespace cellmap::collision {

/// One of our shapes as an FCL collision object: the geometry is made once, setPose() moves it.
class FclShape {
 public:
  explicit FclShape(const Shape& shape);
  /// Places the shape: T_world_shape (the Shape's pose is where it starts). Only the transform:
  /// fcl::collide() does not read the object's world AABB (FclShapeSet updates it for its
  /// manager).
  void setPose(const Eigen::Isometry3d& T_world_shape);
  [[nodiscard]] const fcl::CollisionObjectd& object() const { return *object_; }
  [[nodiscard]] fcl::CollisionObjectd& object() { return *object_; }

 private:
  std::shared_ptr<fcl::CollisionGeometryd> geometry_;
  std::unique_ptr<fcl::CollisionObjectd> object_;
};

/// A robot state's shapes in one FCL broadphase manager (fcl::DynamicAABBTreeCollisionManagerd):
/// the geometries and the manager are made once, setPoses() moves every shape and refits the
/// manager's tree, as a planner using FCL's broadphase does per state.
class FclShapeSet {
 public:
  explicit FclShapeSet(const std::vector<Shape>& shapes);
  FclShapeSet(const FclShapeSet&) = delete;
  FclShapeSet& operator=(const FclShapeSet&) = delete;
  ~FclShapeSet();
  /// Shape k to T_world_shape[k] (one pose per shape, in the order given to the constructor):
  /// setTransform and computeAABB per shape, then manager.update().
  void setPoses(const std::vector<Eigen::Isometry3d>& T_world_shape);
  [[nodiscard]] std::size_t size() const { return shapes_.size(); }
  [[nodiscard]] const fcl::DynamicAABBTreeCollisionManagerd& manager() const { return *manager_; }

 private:
  std::vector<FclShape> shapes_;
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> manager_;
};

/// An fcl::OcTree over a tree we keep owning (it must outlive this object).
class FclOctree {
 public:
  explicit FclOctree(const octomap::OcTree& tree);
  /// FCL's verdict: fcl::collide() with one contact asked for (it stops at the first).
  [[nodiscard]] bool collides(const FclShape& shape) const;
  [[nodiscard]] bool collides(const Shape& shape) const { return collides(FclShape(shape)); }
  /// FCL's broadphase verdict for all the set's shapes at their current poses: one
  /// manager.collide() of the octree against the set, stopping at the first contact.
  [[nodiscard]] bool collides(const FclShapeSet& shapes) const;

 private:
  std::shared_ptr<fcl::OcTreed> octree_;
  std::unique_ptr<fcl::CollisionObjectd> object_;
};

}  // namespace cellmap::collision
