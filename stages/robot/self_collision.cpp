#include "stages/robot/self_collision.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>

#include <algorithm>
#include <cmath>
#include <limits>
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

/// A hull's vertex centroid and the scale about it that moves every face plane out by margin_m.
struct HullScale {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double factor = 1.0;
};

HullScale hullScale(const collision::ConvexHull& hull, double margin_m) {
  HullScale h;
  for (const auto& v : hull.vertices) h.centroid += v;
  h.centroid /= static_cast<double>(std::max<std::size_t>(1, hull.vertices.size()));
  // The nearest face plane from the centroid (inside a closed hull, every plane lies beyond it).
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& t : hull.triangles) {
    const Eigen::Vector3d &a = hull.vertices[static_cast<std::size_t>(t[0])],
                          &b = hull.vertices[static_cast<std::size_t>(t[1])],
                          &c = hull.vertices[static_cast<std::size_t>(t[2])];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (!(n.squaredNorm() > 1e-30)) continue;
    nearest = std::min(nearest, n.normalized().dot(a - h.centroid));
  }
  // A flat or open hull (the loaders refuse them) has no inside to scale from: grown by the
  // margin relative to its size instead.
  if (!(nearest > 1e-12) || !std::isfinite(nearest)) nearest = 1e-12;
  h.factor = 1.0 + margin_m / nearest;
  return h;
}

}  // namespace

collision::Geometry grown(const collision::Geometry& geometry, double margin_m) {
  return std::visit(
      [&](const auto& g) -> collision::Geometry {
        using T = std::decay_t<decltype(g)>;
        if constexpr (std::is_same_v<T, collision::Sphere>) {
          return collision::Sphere{g.radius + margin_m};
        } else if constexpr (std::is_same_v<T, collision::Capsule>) {
          return collision::Capsule{g.radius + margin_m, g.length};
        } else if constexpr (std::is_same_v<T, collision::Box>) {
          return collision::Box{g.size.array() + 2.0 * margin_m};
        } else {
          const HullScale scale = hullScale(g, margin_m);
          collision::ConvexHull out = g;
          for (auto& v : out.vertices) v = scale.centroid + scale.factor * (v - scale.centroid);
          return out;
        }
      },
      geometry);
}

double growthOf(const collision::Geometry& geometry, double margin_m) {
  if (const auto* box = std::get_if<collision::Box>(&geometry)) {
    (void)box;
    return std::sqrt(3.0) * margin_m;
  }
  const auto* hull = std::get_if<collision::ConvexHull>(&geometry);
  if (hull == nullptr) return margin_m;
  const HullScale scale = hullScale(*hull, margin_m);
  double far = 0.0;
  for (const auto& v : hull->vertices) far = std::max(far, (v - scale.centroid).norm());
  return (scale.factor - 1.0) * far;
}

SelfCollisionChecker::SelfCollisionChecker(const RobotModel& robot) : robot_(robot) {
  for (const auto& link : robot.links()) {
    std::vector<Geometry> shapes;
    for (const auto& shape : link.shapes) {
      shapes.push_back({toFcl(grown(shape.geometry, kSelfContactToleranceM)), shape.pose});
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
