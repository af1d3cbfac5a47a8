#include "tests/stages/collision/collision_verdicts.hpp"

#include <sstream>

#include "stages/collision/fcl_reference.hpp"
#include "stages/collision/octree_collider.hpp"

namespace cellmap::collision::test {

namespace {

const char* kindName(const Shape& s) {
  static const char* names[] = {"sphere", "capsule", "box", "hull"};
  return names[s.geometry.index()];
}

// Whether the voxel is an occupied leaf of the tree whose cube touches the shape.
bool isObstacleTouching(const octomap::OcTree& tree, const Voxel& v, const Shape& shape) {
  const octomap::OcTreeNode* node =
      tree.search(v.center.x(), v.center.y(), v.center.z(), static_cast<unsigned>(v.depth));
  if (node == nullptr || tree.nodeHasChildren(node) || !tree.isNodeOccupied(node)) return false;
  const double h = v.size_m / 2;
  return intersectsCube(place(shape), v.center.array() - h, v.center.array() + h);
}

}  // namespace

VerdictComparison compareWithFcl(const octomap::OcTree& tree, const std::vector<Shape>& shapes) {
  const OctreeCollider ours(tree);
  const FclOctree fcl(tree);
  VerdictComparison c;
  for (const auto& shape : shapes) {
    const CollisionResult r = ours.collides(shape);
    const bool reference = fcl.collides(shape);
    ++c.queries;
    c.collisions += reference;
    c.verdicts.push_back(reference);
    if (r.collides && !isObstacleTouching(tree, r.voxel, shape)) ++c.bad_voxels;
    if (r.collides == reference) continue;
    if (c.disagreements++ == 0) {
      std::ostringstream s;
      s << kindName(shape) << " at " << shape.pose.translation().transpose() << ": ours "
        << r.collides << ", FCL " << reference;
      c.first_disagreement = s.str();
    }
  }
  return c;
}

}  // namespace cellmap::collision::test
