#pragma once
/// Poses and trajectories. Transforms name their frames (STYLE 8):
///   T_world_sensor = T_world_flange * T_flange_sensor.
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace cellmap {

using Pose = Eigen::Isometry3d;

/// A pose from position (m) and quaternion in TUM order (qx, qy, qz, qw); the quaternion is
/// normalized. Throws cellmap::Error if it is zero or not finite.
[[nodiscard]] Pose makePose(const Eigen::Vector3d& position, const Eigen::Vector4d& q_xyzw);

/// Quaternion of a pose in TUM order (qx, qy, qz, qw), with qw >= 0.
[[nodiscard]] Eigen::Vector4d quaternionXYZW(const Pose& T);

/// Rotation angle (rad) between two rotations and translation distance (m) between two poses.
[[nodiscard]] double rotationAngle(const Pose& a, const Pose& b);
[[nodiscard]] double translationDistance(const Pose& a, const Pose& b);

/// Linear interpolation of position, slerp of orientation; s in [0, 1].
[[nodiscard]] Pose interpolate(const Pose& a, const Pose& b, double s);

struct StampedPose {
  double t = 0.0;  ///< seconds
  Pose T = Pose::Identity();
};

/// A time-ordered pose log. at(t) interpolates (lerp + slerp) and never extrapolates.
class Trajectory {
 public:
  Trajectory() = default;
  /// Throws cellmap::Error if stamps are not strictly increasing or fewer than one pose.
  explicit Trajectory(std::vector<StampedPose> poses);

  [[nodiscard]] bool empty() const { return poses_.empty(); }
  [[nodiscard]] std::size_t size() const { return poses_.size(); }
  [[nodiscard]] double startTime() const { return poses_.front().t; }
  [[nodiscard]] double endTime() const { return poses_.back().t; }
  [[nodiscard]] const std::vector<StampedPose>& poses() const { return poses_; }

  /// True if t lies within [startTime, endTime].
  [[nodiscard]] bool covers(double t) const;
  /// The interpolated pose at t; throws cellmap::Error if t is outside the log.
  [[nodiscard]] Pose at(double t) const;

 private:
  std::vector<StampedPose> poses_;
};

/// A pose log as the TUM text readTumTrajectory() reads: `# <comment>`, `# t x y z qx qy qz qw`,
/// then one line per pose (t with time_decimals decimals, position and quaternion with 9).
[[nodiscard]] std::string tumText(const std::vector<StampedPose>& poses, const std::string& comment,
                                  int time_decimals = 6);

}  // namespace cellmap
