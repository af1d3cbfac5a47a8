#include "stages/robot/self_collision.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>

#include <type_traits>

namespace cellmap::robot {

struct SelfCollisionChecker::Geometry {
  std::shared_ptr<fcl::CollisionGeometryd> fcl;
  Pose T_link_shape;
};

namespace {

std::shared_ptr<fcl::CollisionGeometryd> toFcl(const collision::Geometry& geometry) {
  return std::visit(
      [](const auto& g) -> std::shared_ptr<fcl::CollisionGeometryd> {
        using T = std::decay_t<decltype(g)>;
        if constexpr (std::is_same_v<T, collision::Sphere>) {
          return std::make_shared<fcl::Sphered>(g.radius);
        } else if constexpr (std::is_same_v<T, collision::Capsule>) {
          return std::make_shared<fcl::Capsuled>(g.radius, g.length);
        } else if constexpr (std::is_same_v<T, collision::Box>) {
          return std::make_shared<fcl::Boxd>(g.size);
        } else {
          auto vertices = std::make_shared<std::vector<fcl::Vector3d>>(g.vertices);
          auto faces = std::make_shared<std::vector<int>>();
          for (const auto& t : g.triangles) faces->insert(faces->end(), {3, t[0], t[1], t[2]});
          return std::make_shared<fcl::Convexd>(vertices, static_cast<int>(g.triangles.size()),
                                                faces);
        }
      },
      geometry);
}

}  // namespace

SelfCollisionChecker::SelfCollisionChecker(const RobotModel& robot) : robot_(robot) {
  for (const auto& link : robot.links()) {
    std::vector<Geometry> shapes;
    for (const auto& shape : link.shapes) {
      shapes.push_back({toFcl(shape.geometry), shape.pose});
      shapes.back().fcl->computeLocalAABB();
    }
    link_geometry_.push_back(std::move(shapes));
  }
}

SelfCollisionChecker::~SelfCollisionChecker() = default;

SelfCollision SelfCollisionChecker::check(const JointVector& q, bool first_only) const {
  const auto T_world_link = robot_.linkPoses(q);
  SelfCollision out;
  const fcl::CollisionRequestd request;
  for (const auto& [i, j] : robot_.collisionPairs()) {
    ++out.pairs_checked;
    bool hit = false;
    for (const auto& a : link_geometry_[i]) {
      for (const auto& b : link_geometry_[j]) {
        fcl::CollisionResultd result;
        const fcl::Transform3d T_a = T_world_link[i] * a.T_link_shape;
        const fcl::Transform3d T_b = T_world_link[j] * b.T_link_shape;
        if (fcl::collide(a.fcl.get(), T_a, b.fcl.get(), T_b, request, result) > 0) {
          hit = true;
          break;
        }
      }
      if (hit) break;
    }
    if (!hit) continue;
    out.colliding.emplace_back(robot_.links()[i].name, robot_.links()[j].name);
    if (first_only) break;
  }
  return out;
}

}  // namespace cellmap::robot
