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

/// What a cloud knows about where its rays came from. A merge of passes knows the least any of
/// them knows.
enum class RayOrigins {
  SensorPoses,  ///< every profile's full sensor pose (line-laser passes, a world cloud's
                ///< trajectory)
  OriginsOnly,  ///< sensor positions only, orientation unknown (identity): per-point or fixed
                ///< origins
  None,         ///< no origins at all: rays are unknown; only stages that cast none may use it
};

/// "sensor poses", "origins only", "none".
[[nodiscard]] const char* rayOriginsName(RayOrigins origins);

struct SensorCloud {
  std::vector<std::string> passes;               ///< pass names
  RayOrigins origins = RayOrigins::SensorPoses;  ///< what profiles[].T_world_sensor means
  std::vector<ProfileInfo> profiles;             ///< every profile that any point refers to
  std::vector<Eigen::Vector3f> points;           ///< world frame, m
  std::vector<float> intensity;                  ///< empty, or one per point
  std::vector<std::uint32_t> profile;            ///< per point: index into profiles

  [[nodiscard]] std::size_t size() const { return points.size(); }
  [[nodiscard]] bool empty() const { return points.empty(); }
  [[nodiscard]] bool hasIntensity() const { return !intensity.empty(); }
  /// Whether origin() is where the point's ray started (false: profiles hold identity poses).
  [[nodiscard]] bool hasOrigins() const { return origins != RayOrigins::None; }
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

/// Throws InputError naming `stage` and the passes if the cloud has no ray origins: for stages
/// that cast rays from them (map.octomap) or read points in their sensor's frame. `what` says what
/// the stage needs them for; `instead` what the user can do besides giving origins at import.
void requireOrigins(const SensorCloud& cloud, const std::string& stage, const std::string& what,
                    const std::string& instead);

/// Throws cellmap::Error if the per-point arrays disagree in length or a profile index is out of
/// range; an invariant check stages run on their inputs.
void checkConsistent(const SensorCloud& cloud);

}  // namespace cellmap
