#pragma once
/// One robot state against a map: every link's and the tool's shapes (RobotModel::worldShapes)
/// against the octree with our OctreeCollider (optionally FCL alongside, which must agree), the
/// robot against itself (SelfCollisionChecker), and the clearance: the smallest distance from any
/// shape to the map (exact for spheres and capsules, within 1e-9 m for boxes and hulls).
///
/// Unknown space is free (as for the collider): check against a Multimap built with
/// `unknown: occupied` to treat unscanned space as an obstacle.
#include <octomap/OcTree.h>

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/core/error.hpp"
#include "stages/check/prepared_robot.hpp"
#include "stages/collision/octree_collider.hpp"
#include "stages/robot/robot_model.hpp"
#include "stages/robot/self_collision.hpp"

namespace cellmap::check {

/// What a state check computes (`cellmap check --query`, plan.check_path's `query`). Each costs
/// on its own: the map collision stops at the first obstacle; the self-collision tests the
/// robot's link pairs (FCL); the clearance is a nearest-obstacle search per shape, the dearest.
struct Query {
  bool collision = true;  ///< the robot's and the tool's shapes against the map
  bool self = true;       ///< the robot against itself
  bool clearance = true;  ///< the distance from the robot's shapes to the map

  /// "all", or a comma-separated list of collision, self, clearance ("collision,self"). Throws
  /// ConfigError at `where` for anything else.
  [[nodiscard]] static Query parse(const std::string& text, const Location& where);
  /// The names asked for, in that order ("collision", "self", "clearance").
  [[nodiscard]] std::vector<std::string> names() const;
  /// The names not asked for.
  [[nodiscard]] std::vector<std::string> skipped() const;
  /// The same for a message: "self, clearance" (empty when all is asked).
  [[nodiscard]] std::string skippedText() const;
  /// The words parse() takes, for messages and help: "all, collision, self, clearance".
  static constexpr const char* kWords = "all, collision, self, clearance";
};

struct StateCheckOptions {
  Query query;  ///< what check() computes
  /// Obstacles farther than this do not count for the clearance (it is then "> max").
  double max_clearance_m = 0.25;
  bool fcl_cross_check = false;  ///< also ask FCL; its verdict is reported beside ours
};

/// The verdict for one joint vector.
struct StateCheck {
  Query query;  ///< what was computed: a field of a part not asked for stays empty
  bool within_limits = true;
  bool collides = false;   ///< a robot or tool shape touches an occupied voxel of the map
  std::string link;        ///< when collides: the link (or "tool") whose shape hit first
  collision::Voxel voxel;  ///< when collides: that voxel (the first found, not the deepest)
  /// The first self-colliding link pair, if any (when self-collision is checked).
  std::optional<std::pair<std::string, std::string>> self_collision;
  /// Min distance to the map over the robot's shapes (0 when one touches it), when an obstacle
  /// lies within max_clearance_m of one; empty: farther.
  std::optional<double> clearance_m;
  std::string clearance_link;        ///< the link of the shape nearest the map
  std::size_t clearance_shapes = 0;  ///< how many shapes the clearance covered
  std::optional<bool> fcl_collides;  ///< FCL's verdict, with fcl_cross_check
  /// Within the limits, and free of what was asked (query): a part not asked for is no proof.
  [[nodiscard]] bool free() const { return within_limits && !collides && !self_collision; }
};

/// Built once per robot and map (the robot's shapes prepared for our collider, its
/// self-collision geometry, the FCL tree); check() is const and only places them at the joint
/// vector. The robot and the tree must outlive the checker.
class StateChecker {
 public:
  StateChecker(const robot::RobotModel& robot, const octomap::OcTree& map,
               StateCheckOptions options = {});
  ~StateChecker();
  StateChecker(const StateChecker&) = delete;
  StateChecker& operator=(const StateChecker&) = delete;

  /// Throws cellmap::Error if q has the wrong number of joints.
  [[nodiscard]] StateCheck check(const robot::JointVector& q) const;

  [[nodiscard]] const robot::RobotModel& robot() const { return robot_; }
  [[nodiscard]] const StateCheckOptions& options() const { return options_; }

 private:
  struct Fcl;
  const robot::RobotModel& robot_;
  StateCheckOptions options_;
  PreparedRobot prepared_;
  collision::OctreeCollider collider_;
  robot::SelfCollisionChecker self_;
  std::unique_ptr<Fcl> fcl_;
};

}  // namespace cellmap::check

namespace cellmap::check {

/// Joint values as a user writes them: each with a unit ("1.2 rad", "90 deg"), or a bare number
/// in `bare_unit`: degrees on the command line and in states files, as a robot's pendant shows
/// them; refused (bare_unit empty) in YAML, where every angle carries its unit (README "Units").
/// Throws ConfigError at `where` for a value that is not an angle.
[[nodiscard]] robot::JointVector parseJointVector(const std::vector<std::string>& values,
                                                  const Location& where,
                                                  const std::string& bare_unit = "deg");

/// "0, 90 deg,-1.2 rad" or "0 90 -45": the values as written (commas if there is one, else
/// whitespace, separate them).
[[nodiscard]] std::vector<std::string> splitJointValues(const std::string& text);

/// One state as a user writes it (splitJointValues, parseJointVector), which must have `dof`
/// values. Throws ConfigError at `where`.
[[nodiscard]] robot::JointVector parseJointText(const std::string& text, std::size_t dof,
                                                const std::string& robot_name,
                                                const Location& where);

/// One state as the user gave it.
struct WrittenState {
  std::string label;                 ///< "line N" (a states file), "state" (--joints)
  std::vector<std::string> written;  ///< the values as written (splitJointValues)
  robot::JointVector q;
};

/// A states file: one joint vector per line (parseJointText), `#` comments, blank lines skipped;
/// each state labelled "line N". Read whole (at most 64 MB) and refused, naming file:line, for a
/// control character, a bad vector, more than `max_states` states or none.
[[nodiscard]] std::vector<WrittenState> readStatesFile(const std::string& file, std::size_t dof,
                                                       const std::string& robot_name,
                                                       std::size_t max_states);

}  // namespace cellmap::check
