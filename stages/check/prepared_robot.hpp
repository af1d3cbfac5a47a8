#pragma once
/// A robot's collision shapes prepared once for the octree collider (collision::prepare: a hull's
/// face normals, edge directions, bounding and inscribed capsules), placed per state: forward
/// kinematics once, then collision::place for each shape. The one way the per-state queries —
/// `cellmap check`, plan.check_path, the process planner — hand a robot to the collider: no shape
/// is prepared again per state (that was 70 % of a state check on the real robots' meshes).
#include <string>
#include <vector>

#include "pipeline/core/geometry.hpp"
#include "stages/collision/octree_collider.hpp"
#include "stages/robot/robot_model.hpp"

namespace cellmap::check {

class PreparedRobot {
 public:
  /// One collision shape of a link (or of the tool).
  struct Part {
    int link = 0;            ///< index into robot.links()
    collision::Shape shape;  ///< as the link holds it: pose T_link_shape
    collision::PreparedGeometry geometry;
  };

  /// The robot must outlive this.
  explicit PreparedRobot(const robot::RobotModel& robot);
  PreparedRobot(const PreparedRobot&) = delete;  // placed shapes point into parts_
  PreparedRobot& operator=(const PreparedRobot&) = delete;

  [[nodiscard]] const robot::RobotModel& robot() const { return robot_; }
  /// The tool's shapes first (it works closest to the part: the likeliest to hit, and the query
  /// stops at the first obstacle), then every link's in links() order.
  [[nodiscard]] const std::vector<Part>& parts() const { return parts_; }
  [[nodiscard]] const std::string& linkName(std::size_t part) const;

  /// Every part's world pose at q (T_world_shape), in parts() order. Throws cellmap::Error if q
  /// has the wrong size.
  [[nodiscard]] std::vector<Pose> poses(const robot::JointVector& q) const;
  /// Every part placed at q, in parts() order, into `placed` (cleared first, its memory reused).
  /// The placed shapes point into this PreparedRobot.
  void place(const robot::JointVector& q, std::vector<collision::PlacedShape>& placed) const;

 private:
  const robot::RobotModel& robot_;
  std::vector<Part> parts_;
};

}  // namespace cellmap::check
