#pragma once
/// The robot's motion during one pass: a straight or circular sweep of the sensor at constant
/// speed, and the flange pose that carries the sensor through it.
#include <Eigen/Core>
#include <string>

#include "pipeline/core/geometry.hpp"

namespace cellmap::sim {

/// One sweep of the sensor, in the world frame.
struct SweepConfig {
  enum class Kind { Line, Arc };
  std::string name = "pass_0";  ///< folder name of the pass in the dataset
  Kind kind = Kind::Line;
  Pose T_world_sensor_start = Pose::Identity();      ///< the sensor at the start of the sweep
  Eigen::Vector3d end = Eigen::Vector3d::Zero();     ///< Line: where the sensor origin ends (m)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< Arc: a point on the rotation axis (m)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   ///< Arc: rotation axis (right hand)
  double angle = 0.0;  ///< Arc: swept angle (rad), sign by the right-hand rule about axis
  double speed = 0.1;  ///< m/s of the sensor origin
};

/// The sweep as a function of time since its start. Before 0 and after duration() the motion
/// continues (the robot runs in and out at speed), so a pose log may start early and end late.
class RobotPass {
 public:
  /// Throws ConfigError (key `passes[i]`…) for a sweep of zero length or a speed <= 0.
  RobotPass(SweepConfig sweep, const Pose& T_flange_sensor, const std::string& key = "passes");

  [[nodiscard]] const SweepConfig& sweep() const { return sweep_; }
  [[nodiscard]] double duration() const { return duration_; }  ///< s
  [[nodiscard]] double length() const { return length_; }      ///< m of the sensor origin's path

  /// The sensor in the world at tau seconds since the sweep's start.
  [[nodiscard]] Pose T_world_sensor(double tau) const;
  /// The flange as commanded: T_world_flange = T_world_sensor * T_flange_sensor⁻¹.
  [[nodiscard]] Pose T_world_flange(double tau) const;

 private:
  SweepConfig sweep_;
  Pose T_sensor_flange_;
  double length_ = 0.0;
  double duration_ = 0.0;
};

/// A rigid error of magnitude translation (m) and rotation (rad) in seeded random directions:
/// what separates where a robot says its flange is from where it is, constant over one pass and
/// applied in the flange frame: T_world_flange_true = T_world_flange_reported * E.
[[nodiscard]] Pose randomRigidError(double translation, double rotation, unsigned seed);

}  // namespace cellmap::sim
