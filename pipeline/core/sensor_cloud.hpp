#pragma once
/// The point cloud that flows between the load, registration, filter and mapping stages: world-
/// frame points that remember their ray. Every point belongs to one profile; a profile knows its
/// pass and the sensor pose it was recorded from, so a point's ray is
/// profiles[profile[i]].origin() -> points[i].
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace cellmap {

struct ProfileInfo {
  std::uint32_t pass = 0;   ///< index into SensorCloud::passes
  std::uint32_t index = 0;  ///< row of the profile in its pass
  double stamp = 0.0;       ///< sensor time, s
  Eigen::Isometry3d T_world_sensor = Eigen::Isometry3d::Identity();

  [[nodiscard]] Eigen::Vector3d origin() const { return T_world_sensor.translation(); }
};

struct SensorCloud {
  std::vector<std::string> passes;      ///< pass names
  std::vector<ProfileInfo> profiles;    ///< every profile that any point refers to
  std::vector<Eigen::Vector3f> points;  ///< world frame, m
  std::vector<float> intensity;         ///< empty, or one per point
  std::vector<std::uint32_t> profile;   ///< per point: index into profiles

  [[nodiscard]] std::size_t size() const { return points.size(); }
  [[nodiscard]] bool empty() const { return points.empty(); }
  [[nodiscard]] bool hasIntensity() const { return !intensity.empty(); }
  [[nodiscard]] Eigen::Vector3d origin(std::size_t i) const {
    return profiles[profile[i]].origin();
  }

  void reserve(std::size_t n) {
    points.reserve(n);
    profile.reserve(n);
  }
  /// Appends a point; pass intensity only if the cloud carries intensity.
  void push(const Eigen::Vector3f& p, std::uint32_t profile_index) {
    points.push_back(p);
    profile.push_back(profile_index);
  }
};

/// Keeps the points whose flag is set, in order (intensity and profile follow); profiles and
/// passes are kept as they are.
[[nodiscard]] SensorCloud selectPoints(const SensorCloud& cloud, const std::vector<bool>& keep);

/// Throws cellmap::Error if the per-point arrays disagree in length or a profile index is out of
/// range; an invariant check stages run on their inputs.
void checkConsistent(const SensorCloud& cloud);

}  // namespace cellmap
