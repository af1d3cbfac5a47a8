#include "stages/check/state_check.hpp"

#include <algorithm>

#include "pipeline/core/error.hpp"
#include "pipeline/core/units.hpp"
#include "stages/collision/fcl_reference.hpp"

namespace cellmap::check {

struct StateChecker::Fcl {
  explicit Fcl(const octomap::OcTree& map) : tree(map) {}
  collision::FclOctree tree;
};

StateChecker::StateChecker(const robot::RobotModel& robot, const octomap::OcTree& map,
                           StateCheckOptions options)
    : robot_(robot), options_(options), collider_(map), self_(robot) {
  if (options_.fcl_cross_check) fcl_ = std::make_unique<Fcl>(map);
}

StateChecker::~StateChecker() = default;

StateCheck StateChecker::check(const robot::JointVector& q) const {
  if (static_cast<std::size_t>(q.size()) != robot_.dof())
    throw Error("expected " + std::to_string(robot_.dof()) + " joint values for " + robot_.name() +
                ", got " + std::to_string(q.size()));
  StateCheck r;
  r.within_limits = robot_.withinLimits(q, 1e-9);
  // The tool first: it works closest to the part, so it is the likeliest to hit (early exit).
  std::vector<robot::WorldShape> placed = robot_.worldShapes(q);
  std::stable_partition(placed.begin(), placed.end(),
                        [](const robot::WorldShape& s) { return s.link == robot::kToolLink; });
  std::vector<collision::Shape> shapes;
  shapes.reserve(placed.size());
  for (const auto& s : placed) shapes.push_back(s.shape);
  const collision::CollisionResult hit = collider_.collides(shapes);
  r.collides = hit.collides;
  if (hit.collides) {
    r.link = placed[static_cast<std::size_t>(hit.shape_index)].link;
    r.voxel = hit.voxel;
  }
  if (fcl_) {
    bool any = false;
    for (const auto& s : shapes) any = any || fcl_->tree.collides(s);
    r.fcl_collides = any;
  }
  if (options_.self_collision) {
    const robot::SelfCollision self = self_.check(q, true);
    if (self.collides()) r.self_collision = self.colliding.front();
  }
  if (options_.clearance) {
    for (const auto& s : placed) {
      ++r.clearance_shapes;
      const double limit = r.clearance_m ? *r.clearance_m : options_.max_clearance_m;
      const collision::ClearanceResult c = collider_.clearance(s.shape, limit);
      if (c.found && (!r.clearance_m || c.distance_m < *r.clearance_m)) {
        r.clearance_m = c.distance_m;
        r.clearance_link = s.link;
      }
    }
  }
  return r;
}

}  // namespace cellmap::check

namespace cellmap::check {

robot::JointVector parseJointVector(const std::vector<std::string>& values, const Location& where) {
  robot::JointVector q(static_cast<Eigen::Index>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto v = parseQuantity(values[i], Quantity::Angle, "deg");
    if (!v)
      throw ConfigError("joint " + std::to_string(i + 1) +
                            ": expected an angle (degrees, or with "
                            "a unit: 1.2 rad), got '" +
                            values[i] + "'",
                        where);
    q[static_cast<Eigen::Index>(i)] = *v;
  }
  return q;
}

}  // namespace cellmap::check
