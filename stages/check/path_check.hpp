#pragma once
/// A process path checked for a robot: tool poses every `step` along the (world) path, IK at each
/// (the solution nearest the previous pose's, the first nearest `home`), and every pose's state
/// checked against the map and the robot itself (state_check.hpp).
///
/// Orientation along the path: slerped between the two waypoints of a segment when both give
/// one, the one given when only one does, else the default tool orientation: the torch pointing
/// down (TCP z along world -z, TCP x along world x), turned by `heading` about world z and tilted
/// by `tilt` about the TCP's x axis — or a fixed world orientation (`tool_orientation`).
#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/error.hpp"
#include "pipeline/core/process_path.hpp"
#include "pipeline/core/progress_callback.hpp"
#include "stages/check/state_check.hpp"

namespace cellmap::check {

struct PathCheckOptions {
  double step_m = 0.001;  ///< distance between checked poses along a segment
  double heading_rad = 0.0;
  double tilt_rad = 0.0;
  /// Replaces the torch-down default for waypoints without an orientation (T_world_tcp's).
  std::optional<Eigen::Quaterniond> tool_orientation;
  /// The joint vector the first pose's IK solution is chosen nearest to (empty: the robot's
  /// home from its ROBOT.yaml, else all zeros).
  robot::JointVector home;
  /// A larger change of any joint between neighbouring poses is a jump (a configuration flip).
  double max_joint_jump_rad = 30.0 * M_PI / 180.0;
  std::size_t max_examples = 5;  ///< offending poses kept per class
  /// The most tool poses samplePath() makes: a path whose length over `step_m` would make more is
  /// refused before anything is allocated (each pose costs an IK and a collision check).
  std::size_t max_poses = kDefaultMaxPoses;
  /// How messages name step_m and max_poses: the config keys, or a command's options.
  std::string step_key = "step", max_poses_key = "max_poses";
  /// Throws ConfigError naming the member (step_m, max_joint_jump_rad, max_poses).
  void validate() const;

  static constexpr std::size_t kDefaultMaxPoses = 1'000'000;
};

/// One checked pose.
struct PosePoint {
  std::size_t index = 0;    ///< along the whole path
  std::size_t segment = 0;  ///< 0-based: from waypoint `segment` to `segment + 1`
  Pose T_world_tcp = Pose::Identity();
  bool reachable = false;       ///< IK gave a joint vector within the limits
  robot::JointVector q;         ///< the chosen one, when reachable
  StateCheck state;             ///< when reachable
  double joint_jump_rad = 0.0;  ///< largest joint change from the previous reachable pose
  bool jump = false;
};

struct PathCheck {
  Query query;  ///< what each pose's state check computed (the other counts stay 0)
  std::size_t poses = 0, unreachable = 0, colliding = 0, self_colliding = 0, jumps = 0;
  std::optional<double> min_clearance_m;  ///< over the reachable poses (see StateCheck)
  double max_joint_jump_rad = 0.0;
  /// Poses where FCL (fcl_cross_check) found a collision our collider did not; 0 without it.
  std::size_t fcl_disagreements = 0;
  /// Poses our collider calls colliding and FCL free: at contact (within kContactToleranceM, or
  /// where FCL's narrow phase misses a shallow penetration), by design.
  std::size_t fcl_free_ours_not = 0;
  /// The first max_examples poses of each class.
  std::vector<PosePoint> unreachable_examples, colliding_examples, self_colliding_examples,
      jump_examples;
  double seconds = 0.0;
  [[nodiscard]] bool ok() const {
    return unreachable == 0 && colliding == 0 && self_colliding == 0 && jumps == 0;
  }
};

/// A tool orientation as a user writes it: four numbers, a quaternion [qx, qy, qz, qw] (normalized;
/// all zero refused), or three angles [roll, pitch, yaw] about world x, y, z (R = Rz(yaw) *
/// Ry(pitch) * Rx(roll)), each in degrees or with a unit (180 deg, 3.1416 rad). The torch down
/// is [0, 1, 0, 0] or [180, 0, 0]. Throws ConfigError at `where` otherwise.
/// Bare angles are in `bare_unit` (parseJointVector's rule: refused where it is empty).
[[nodiscard]] Eigen::Quaterniond parseToolOrientation(const std::vector<std::string>& values,
                                                      const Location& where,
                                                      const std::string& bare_unit = "deg");

/// How many tool poses samplePath() makes for the path at `step_m` (as a double: it may be far
/// beyond what fits in memory).
[[nodiscard]] double countPathPoses(const ProcessPath& path, double step_m);

/// The tool poses along the path (positions every step, both ends of each segment included; a
/// single waypoint gives one pose). The path must be in the world frame (ConfigError otherwise).
/// Throws ConfigError naming step_key and max_poses_key when it would make more than max_poses.
[[nodiscard]] std::vector<std::pair<std::size_t, Pose>> samplePath(const ProcessPath& path,
                                                                   const PathCheckOptions& options);

/// IK along tool poses (samplePath()'s) as checkPath() chooses it: at each pose the solution
/// nearest the previous reachable pose's, the first nearest `home`; nullopt where none is within
/// the limits.
[[nodiscard]] std::vector<std::optional<robot::JointVector>> solveAlong(
    const robot::RobotModel& robot, const std::vector<std::pair<std::size_t, Pose>>& poses,
    const robot::JointVector& home);

/// Checks every sampled pose with `checker`; `progress` counts the poses checked.
[[nodiscard]] PathCheck checkPath(const StateChecker& checker, const ProcessPath& path,
                                  const PathCheckOptions& options,
                                  const ProgressCallback& progress = {});

}  // namespace cellmap::check
