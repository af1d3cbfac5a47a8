#pragma once
/// A line-laser triangulation sensor: a laser fan in the sensor's x–z plane and a camera that
/// looks at that plane from a baseline along the sensor's +y axis.
#include <Eigen/Core>
#include <random>
#include <string>
#include <vector>

#include "pipeline/core/error.hpp"
#include "pipeline/core/geometry.hpp"
#include "tools/simulator/scene.hpp"

namespace cellmap::sim {

/// Parameters of the sensor, SI units. The sensor frame: the emitter is the origin, the laser
/// plane is the x–z plane, x along the line, z the range direction away from the sensor. The
/// camera sits at (0, baseline, z_camera) and looks at the point (0, 0, standoff) at
/// triangulation_angle to the z axis, so z_camera = standoff − baseline / tan(angle).
struct LineLaserConfig {
  /// Rays of the fan = columns of the camera.
  std::size_t points_per_profile = 1280;
  /// m, length of the laser line at the standoff.
  double field_width = 0.300;
  /// m, emitter to the middle of the measuring range (along z).
  double standoff = 0.400;
  /// m, depth of the measuring range in z, centred on the standoff.
  double measuring_range = 0.300;
  /// rad (25°), between the camera's view of the standoff point and the laser's z axis.
  double triangulation_angle = 0.4363323129985824;
  /// m, camera offset along +y; 0: standoff · tan(angle), the camera level with the emitter.
  double baseline = 0.0;
  /// Profiles per second.
  double profile_rate_hz = 500.0;
  /// m, 1 σ of the Gaussian range error along the laser ray.
  double range_noise = 0.0001;
  /// rad (70°), incidence (of the laser or the camera) where returns start to drop out.
  double dropout_start_angle = 1.2217304763960306;
  /// rad (85°), incidence where no return is left; the loss is linear in between.
  double dropout_full_angle = 1.4835298641951802;
  /// Probability per ray of a spurious return (multiple reflection) anywhere in the range.
  double outlier_rate = 0.0005;

  /// Throws ConfigError naming `key_prefix`.<member> for a value out of range.
  void validate(const std::string& key_prefix = "sensor") const;
  /// Nearest and farthest z of the measuring range (m).
  [[nodiscard]] double nearZ() const { return standoff - measuring_range / 2; }
  [[nodiscard]] double farZ() const { return standoff + measuring_range / 2; }
  /// The camera's position in the sensor frame.
  [[nodiscard]] Eigen::Vector3d cameraPosition() const;
  /// The effective baseline (m).
  [[nodiscard]] double effectiveBaseline() const;
};

/// One profile: points_per_profile points in the sensor frame (NaN for no return) and counts.
struct Profile {
  std::vector<Eigen::Vector3f> points;
  std::size_t valid = 0;     ///< returns recorded (outliers included)
  std::size_t dropouts = 0;  ///< surface seen by laser and camera but lost at grazing incidence
  std::size_t outliers = 0;  ///< spurious returns
};

/// The sensor model. A ray yields a point only if the laser reaches the surface first, the point
/// lies in the measuring range, its surface faces the camera and the camera→point segment is
/// unobstructed — so a step casts a laser shadow on one side and a camera shadow on the other.
class LineLaserSensor {
 public:
  explicit LineLaserSensor(LineLaserConfig config);

  [[nodiscard]] const LineLaserConfig& config() const { return config_; }
  /// Unit direction of fan ray i in the sensor frame.
  [[nodiscard]] const Eigen::Vector3d& rayDirection(std::size_t i) const { return directions_[i]; }

  /// Casts one profile at T_world_sensor. Random draws (noise, dropouts, outliers) come from rng
  /// in a fixed order, so the same seed gives the same profile.
  [[nodiscard]] Profile scan(const Scene& scene, const Pose& T_world_sensor,
                             std::mt19937& rng) const;

 private:
  LineLaserConfig config_;
  std::vector<Eigen::Vector3d> directions_;
};

}  // namespace cellmap::sim
