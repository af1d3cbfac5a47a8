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
  object_->computeAABB();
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

}  // namespace cellmap::collision
