#pragma once
/// Joint-space motion planning with OMPL: from one joint configuration to another within joint
/// limits, a state valid when the caller's check says so (a collision query against a map), the
/// motion between states checked at a fixed joint step. Planners: RRTConnect (fast, any path) and
/// RRT* (asymptotically optimal: keeps improving the path until the time limit).
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

namespace cellmap::planning {

using Joints = Eigen::VectorXd;

struct JointLimits {
  Joints lower, upper;  ///< rad (or m for a prismatic joint), lower < upper per joint
};

struct PlannerOptions {
  /// "rrt_connect" or "rrt_star".
  std::string planner = "rrt_connect";
  /// Wall time the planner may take (s). RRTConnect stops at the first path; RRT* uses all of it.
  double time_limit_s = 5.0;
  /// Largest joint step (rad, max over the joints) between two checked states of a motion.
  double joint_step_rad = 0.01;
  /// Shortcut and smooth the path found (OMPL's PathSimplifier), every state still checked.
  bool simplify = true;
  /// The path returned has a state at least every joint_step_rad (ready to be re-checked).
  bool interpolate = true;

  /// Throws ConfigError naming the key ("planner", "time_limit", "joint_step") and the rule.
  void validate() const;
};

/// What a planning request gave.
struct PlanResult {
  bool solved = false;       ///< an exact path from start to goal was found
  std::vector<Joints> path;  ///< start ... goal when solved
  double seconds = 0.0;      ///< planning (and simplification) wall time
  double length = 0.0;       ///< sum of the joint-space (Euclidean) lengths of its segments
  long checks = 0;           ///< state validity checks made
};

/// The validity of one state; called from the planning thread only.
using StateCheck = std::function<bool(const Joints&)>;

/// Plans from start to goal. Throws InputError when the limits are malformed, start or goal has
/// the wrong size, is outside the limits, or is itself invalid (naming which), and ConfigError
/// on invalid options. A goal that cannot be reached within the time limit gives solved = false.
[[nodiscard]] PlanResult plan(const JointLimits& limits, const Joints& start, const Joints& goal,
                              const StateCheck& valid, const PlannerOptions& options = {});

/// The joint-space length of a path (sum of its segments' Euclidean norms).
[[nodiscard]] double pathLength(const std::vector<Joints>& path);

/// The path with states inserted (linear in joint space) until `motion(a, b)` <= max_step for
/// every pair of neighbours, e.g. the largest Cartesian displacement of the tool between two
/// configurations: the form a path is re-checked in against the full-resolution map. Throws
/// InputError if max_step is not positive or a segment needs more than 2^20 pieces.
[[nodiscard]] std::vector<Joints> densify(
    const std::vector<Joints>& path, double max_step,
    const std::function<double(const Joints&, const Joints&)>& motion);

}  // namespace cellmap::planning
