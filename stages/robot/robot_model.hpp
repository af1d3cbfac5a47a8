#pragma once
/// A robot as the collision checks and the planner see it: a serial chain of joints from its base
/// link to its tip link (the flange), the collision shapes of every link, a tool at the tip with
/// its tool centre point (TCP), and where the base stands in the cell. Forward kinematics places
/// every link and shape in the world; inverse kinematics (OPW, analytic) gives every joint vector
/// that puts the TCP at a world pose; self-collision pairs are the links that are neither fixed
/// to each other nor joined by one joint.
///
/// Built from a ROBOT.yaml and its URDF by loadRobot() (stages/robot/robot_yaml.hpp), or from a
/// RobotDescription in code.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/core/geometry.hpp"
#include "stages/collision/shapes.hpp"
#include "stages/robot/opw.hpp"

namespace cellmap::robot {

/// One movable joint of the chain.
struct Joint {
  enum class Type { Revolute, Prismatic };
  std::string name;
  Type type = Type::Revolute;
  std::string parent_link;
  std::string child_link;
  Pose T_parent_joint = Pose::Identity();           ///< the joint's origin in its parent link
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit, in the joint's frame
  double lower = 0.0;                               ///< rad (revolute) or m (prismatic)
  double upper = 0.0;
};

/// A rigid part of the robot: a URDF link, or the tool.
struct Link {
  std::string name;
  /// The chain frame it moves with: -1 the base link, i the child side of joint i.
  int frame = -1;
  Pose T_frame_link = Pose::Identity();
  std::vector<collision::Shape> shapes;  ///< in the link's frame
  std::string parent;                    ///< the link it hangs from (empty for the base link)
};

/// The name the tool's shapes carry in worldShapes() and self-collision results.
inline const std::string kToolLink = "tool";

/// Everything a RobotModel is made of, as read from a ROBOT.yaml and its URDF.
struct RobotDescription {
  std::string name;
  std::vector<Joint> joints;  ///< chain order, base to tip
  std::vector<Link> links;    ///< links[0] is the base link; the tool is added by RobotModel
  int tip = 0;                ///< index of the tip link (the flange, e.g. tool0)
  Pose T_world_base = Pose::Identity();
  Pose T_tip_tcp = Pose::Identity();
  std::vector<collision::Shape> tool_shapes;  ///< in the tip link's frame
  std::optional<OpwParameters> opw;           ///< base link to tip link
  /// Link pairs never checked against each other, on top of the adjacent ones.
  std::vector<std::pair<std::string, std::string>> ignore_pairs;
  /// The robot's rest configuration (dof() values within the limits), if the description gives
  /// one: where planning starts and the first IK solution along a path is chosen nearest to.
  std::optional<JointVector> home;
};

/// A shape placed in the world, with the link it belongs to.
struct WorldShape {
  std::string link;
  collision::Shape shape;  ///< pose: T_world_shape
};

class RobotModel {
 public:
  /// Checks the description (joint parents in chain order, link names unique, ignore pairs
  /// naming links, OPW only for six revolute joints, home of dof() values within the limits);
  /// throws cellmap::Error otherwise.
  explicit RobotModel(RobotDescription description);

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] std::size_t dof() const { return joints_.size(); }
  [[nodiscard]] const std::vector<Joint>& joints() const { return joints_; }
  /// The URDF links in chain order, then the tool (named kToolLink).
  [[nodiscard]] const std::vector<Link>& links() const { return links_; }
  /// Index into links(), or -1.
  [[nodiscard]] int linkIndex(const std::string& name) const;
  [[nodiscard]] const Pose& T_world_base() const { return T_world_base_; }
  [[nodiscard]] const Pose& T_tip_tcp() const { return T_tip_tcp_; }
  [[nodiscard]] const std::optional<OpwParameters>& opw() const { return opw_; }
  /// The description's home configuration, if it gives one.
  [[nodiscard]] const std::optional<JointVector>& home() const { return home_; }
  /// home() if given, else all zeros: the default start of planning and path checks.
  [[nodiscard]] JointVector homeOrZero() const;

  /// True if q has dof() values, each within its joint's limits (plus `slack`).
  [[nodiscard]] bool withinLimits(const JointVector& q, double slack = 0.0) const;
  /// Every link's world pose, in links() order. Throws cellmap::Error if q has the wrong size.
  [[nodiscard]] std::vector<Pose> linkPoses(const JointVector& q) const;
  /// The tip link (flange) relative to the base link, by the URDF chain.
  [[nodiscard]] Pose T_base_tip(const JointVector& q) const;
  [[nodiscard]] Pose T_world_tip(const JointVector& q) const;
  [[nodiscard]] Pose T_world_tcp(const JointVector& q) const;
  /// Every link's and the tool's shapes in the world: one flat list for the collision queries.
  [[nodiscard]] std::vector<WorldShape> worldShapes(const JointVector& q) const;

  /// Every joint vector within the limits that puts the TCP at T_world_tcp: the up to 8 OPW
  /// configurations, each with its +-2 pi twins where a joint's range allows. Empty when the
  /// pose is out of reach or out of the limits. Throws cellmap::Error without OPW parameters.
  [[nodiscard]] std::vector<JointVector> inverse(const Pose& T_world_tcp) const;

  /// Largest disagreement between OPW forward kinematics and the URDF chain over `samples`
  /// fixed pseudo-random joint vectors within the limits: {metres, radians}.
  [[nodiscard]] std::pair<double, double> opwAgreement(int samples = 64) const;

  /// The link pairs (indices into links(), both with shapes) self-collision checks: not moving
  /// with the same chain frame, not adjacent (one the parent of the other, where links without
  /// shapes count as absent: a tool on a bare tool0 is adjacent to link_6), not in the ignore
  /// list.
  [[nodiscard]] const std::vector<std::pair<int, int>>& collisionPairs() const {
    return collision_pairs_;
  }

 private:
  [[nodiscard]] std::vector<Pose> chainFrames(const JointVector& q) const;
  void checkJointVector(const JointVector& q) const;

  std::string name_;
  std::vector<Joint> joints_;
  std::vector<Link> links_;
  std::vector<int> joint_parent_;  ///< per joint, its parent link's index in links_
  int tip_ = 0;
  Pose T_world_base_ = Pose::Identity();
  Pose T_tip_tcp_ = Pose::Identity();
  std::optional<OpwParameters> opw_;
  std::optional<JointVector> home_;
  std::vector<std::pair<int, int>> collision_pairs_;
};

/// The joint vector nearest to `reference` (Euclidean in joint space); solutions must not be
/// empty.
[[nodiscard]] const JointVector& nearest(const std::vector<JointVector>& solutions,
                                         const JointVector& reference);

}  // namespace cellmap::robot
