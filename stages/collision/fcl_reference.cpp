#include "stages/collision/fcl_reference.hpp"

#include <vector>

namespace cellmap::collision {

namespace {

std::shared_ptr<fcl::CollisionGeometryd> toFcl(const Sphere& s) {
  return std::make_shared<fcl::Sphered>(s.radius);
}

std::shared_ptr<fcl::CollisionGeometryd> toFcl(const Capsule& c) {
  return std::make_shared<fcl::Capsuled>(c.radius, c.length);
}

std::shared_ptr<fcl::CollisionGeometryd> toFcl(const Box& b) {
  return std::make_shared<fcl::Boxd>(b.size);
}

std::shared_ptr<fcl::CollisionGeometryd> toFcl(const ConvexHull& h) {
  auto vertices =
      std::make_shared<std::vector<fcl::Vector3d>>(h.vertices.begin(), h.vertices.end());
  auto faces = std::make_shared<std::vector<int>>();
  faces->reserve(4 * h.triangles.size());
  for (const auto& t : h.triangles) faces->insert(faces->end(), {3, t[0], t[1], t[2]});
  return std::make_shared<fcl::Convexd>(vertices, static_cast<int>(h.triangles.size()), faces);
}

}  // namespace

FclShape::FclShape(const Shape& shape)
    : geometry_(std::visit([](const auto& g) { return toFcl(g); }, shape.geometry)),
      object_(std::make_unique<fcl::CollisionObjectd>(geometry_, shape.pose)) {}

void FclShape::setPose(const Eigen::Isometry3d& T_world_shape) {
  object_->setTransform(T_world_shape);
}

FclShapeSet::FclShapeSet(const std::vector<Shape>& shapes)
    : manager_(std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>()) {
  shapes_.reserve(shapes.size());
  std::vector<fcl::CollisionObjectd*> objects;
  for (const Shape& s : shapes) objects.push_back(&shapes_.emplace_back(s).object());
  // Walk the octree's nodes against the AABB tree (FCL's default treats the whole octree as one
  // geometry and calls back once per shape whose AABB meets the octree's: the per-shape descent).
  manager_->octree_as_geometry_collide = false;
  manager_->registerObjects(objects);
  manager_->setup();
}

FclShapeSet::~FclShapeSet() = default;

void FclShapeSet::setPoses(const std::vector<Eigen::Isometry3d>& T_world_shape) {
  for (std::size_t k = 0; k < shapes_.size(); ++k) {
    fcl::CollisionObjectd& object = shapes_[k].object();
    object.setTransform(T_world_shape[k]);
    object.computeAABB();
  }
  manager_->update();
}

FclOctree::FclOctree(const octomap::OcTree& tree)
    : octree_(std::make_shared<fcl::OcTreed>(
          std::shared_ptr<const octomap::OcTree>(&tree, [](const octomap::OcTree*) {}))),
      object_(std::make_unique<fcl::CollisionObjectd>(octree_, fcl::Transform3d::Identity())) {}

bool FclOctree::collides(const FclShape& shape) const {
  const fcl::CollisionRequestd request;  // one contact, no cost sources, libccd
  fcl::CollisionResultd result;
  return fcl::collide(object_.get(), &shape.object(), request, result) > 0;
}

namespace {

struct FirstContact {
  fcl::CollisionRequestd request;  // one contact, no cost sources, libccd
  fcl::CollisionResultd result;
  bool collides = false;
};

// FCL's broadphase calls this with a shape and an octree cell (a box) whose AABBs overlap; true
// stops the walk. Cells that are not occupied (unknown space, leaves below the occupancy
// threshold) are free, as in the per-shape descent (fcl::collide would drop them too: its shape
// leaf test asks both geometries isOccupied(); checking first skips the call); the narrow phase
// is the one the per-shape descent runs, the cell's box first.
bool firstContact(fcl::CollisionObjectd* shape, fcl::CollisionObjectd* cell, void* data) {
  auto& d = *static_cast<FirstContact*>(data);
  if (!cell->collisionGeometry()->isOccupied()) return false;
  d.collides = fcl::collide(cell, shape, d.request, d.result) > 0;
  return d.collides;
}

}  // namespace

bool FclOctree::collides(const FclShapeSet& shapes) const {
  FirstContact data;
  shapes.manager().collide(object_.get(), &data, firstContact);
  return data.collides;
}

}  // namespace cellmap::collision
