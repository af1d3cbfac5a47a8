#include "tools/simulator/robot_pass.hpp"

#include <cmath>
#include <random>

#include "pipeline/core/error.hpp"

namespace cellmap::sim {

RobotPass::RobotPass(SweepConfig sweep, const Pose& T_flange_sensor, const std::string& key)
    : sweep_(std::move(sweep)), T_sensor_flange_(T_flange_sensor.inverse()) {
  if (!(sweep_.speed > 0))
    throw ConfigError("must be > 0, got " + std::to_string(sweep_.speed),
                      Location{{}, std::nullopt, key + ".speed_mm_s"});
  const Eigen::Vector3d start = sweep_.T_world_sensor_start.translation();
  if (sweep_.kind == SweepConfig::Kind::Line) {
    length_ = (sweep_.end - start).norm();
  } else {
    if (sweep_.axis.norm() < 1e-12)
      throw ConfigError("the arc axis must not be zero", Location{{}, std::nullopt, key + ".axis"});
    sweep_.axis.normalize();
    const Eigen::Vector3d r = start - sweep_.center;
    const double radius = (r - sweep_.axis * sweep_.axis.dot(r)).norm();
    length_ = radius * std::abs(sweep_.angle);
  }
  if (!(length_ > 1e-9))
    throw ConfigError("the sweep has zero length", Location{{}, std::nullopt, key});
  duration_ = length_ / sweep_.speed;
}

Pose RobotPass::T_world_sensor(double tau) const {
  const double s = tau / duration_;
  const Pose& T0 = sweep_.T_world_sensor_start;
  if (sweep_.kind == SweepConfig::Kind::Line) {
    Pose T = T0;
    T.translation() = T0.translation() + s * (sweep_.end - T0.translation());
    return T;
  }
  // Rotate the start pose about the axis through center.
  Pose R = Pose::Identity();
  R.linear() = Eigen::AngleAxisd(s * sweep_.angle, sweep_.axis).toRotationMatrix();
  R.translation() = sweep_.center - R.linear() * sweep_.center;
  return R * T0;
}

Pose RobotPass::T_world_flange(double tau) const { return T_world_sensor(tau) * T_sensor_flange_; }

Pose randomRigidError(double translation, double rotation, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  auto direction = [&] {
    Eigen::Vector3d v;
    do v = Eigen::Vector3d(g(rng), g(rng), g(rng));
    while (v.norm() < 1e-6);
    return v.normalized();
  };
  const Eigen::Vector3d t = direction() * translation;
  const Eigen::Vector3d axis = direction();
  Pose E = Pose::Identity();
  E.linear() = Eigen::AngleAxisd(rotation, axis).toRotationMatrix();
  E.translation() = t;
  return E;
}

}  // namespace cellmap::sim
