#include "tools/simulator/line_laser_sensor.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "pipeline/core/error.hpp"

namespace cellmap::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const std::string& key, const std::string& rule, double value) {
  if (ok) return;
  std::ostringstream msg;
  msg << rule << ", got " << value;
  throw ConfigError(msg.str(), Location{{}, std::nullopt, key});
}

/// 0 below start, 1 above full, linear between.
double ramp(double angle, double start, double full) {
  if (angle <= start) return 0.0;
  if (angle >= full) return 1.0;
  return (angle - start) / (full - start);
}

}  // namespace

void LineLaserConfig::validate(const std::string& p) const {
  require(points_per_profile >= 2 && points_per_profile <= 65536, p + ".points_per_profile",
          "must be in 2 … 65536", static_cast<double>(points_per_profile));
  require(field_width > 0, p + ".field_width", "must be > 0", field_width);
  require(standoff > 0, p + ".standoff", "must be > 0", standoff);
  require(measuring_range > 0 && measuring_range < 2 * standoff, p + ".measuring_range",
          "must be > 0 and < 2 × standoff", measuring_range);
  require(triangulation_angle > 0 && triangulation_angle < kPi / 2, p + ".triangulation_angle",
          "must be in (0, 90°)", triangulation_angle);
  require(baseline >= 0, p + ".baseline", "must be >= 0 (0: derived)", baseline);
  require(profile_rate_hz > 0, p + ".profile_rate_hz", "must be > 0", profile_rate_hz);
  require(range_noise >= 0, p + ".range_noise", "must be >= 0", range_noise);
  require(dropout_start_angle >= 0 && dropout_start_angle <= kPi / 2, p + ".dropout_start_angle",
          "must be in [0, 90°]", dropout_start_angle);
  require(dropout_full_angle > dropout_start_angle && dropout_full_angle <= kPi / 2,
          p + ".dropout_full_angle", "must be > dropout_start_angle and <= 90°",
          dropout_full_angle);
  require(outlier_rate >= 0 && outlier_rate <= 1, p + ".outlier_rate", "must be in [0, 1]",
          outlier_rate);
}

double LineLaserConfig::effectiveBaseline() const {
  return baseline > 0 ? baseline : standoff * std::tan(triangulation_angle);
}

Eigen::Vector3d LineLaserConfig::cameraPosition() const {
  const double b = effectiveBaseline();
  return Eigen::Vector3d(0.0, b, standoff - b / std::tan(triangulation_angle));
}

LineLaserSensor::LineLaserSensor(LineLaserConfig config) : config_(config) {
  config_.validate();
  // Rays evenly spaced along the line at the standoff, as the camera's columns would be.
  const std::size_t n = config_.points_per_profile;
  directions_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x =
        config_.field_width * (static_cast<double>(i) / static_cast<double>(n - 1) - 0.5);
    directions_.push_back(Eigen::Vector3d(x, 0.0, config_.standoff).normalized());
  }
}

Profile LineLaserSensor::scan(const Scene& scene, const Pose& T_world_sensor,
                              std::mt19937& rng) const {
  const auto& c = config_;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Eigen::Vector3d emitter = T_world_sensor.translation();
  const Eigen::Vector3d camera = T_world_sensor * c.cameraPosition();
  const Eigen::Matrix3d R = T_world_sensor.rotation();
  const double near_z = c.nearZ(), far_z = c.farZ();
  // Offsets that keep a ray from hitting the surface it starts on (float BVH, metres).
  constexpr double kSurfaceEps = 2e-5;

  std::normal_distribution<double> noise(0.0, c.range_noise);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  Profile profile;
  profile.points.assign(c.points_per_profile, Eigen::Vector3f(nan, nan, nan));
  for (std::size_t i = 0; i < c.points_per_profile; ++i) {
    const Eigen::Vector3d& d_s = directions_[i];
    // Every ray draws the same numbers, whatever happens to it: a profile's randomness
    // does not depend on the geometry of the rays before it.
    const double u_outlier = uniform(rng);
    const double u_keep = uniform(rng);
    const double u_outlier_z = uniform(rng);
    const double e_range = c.range_noise > 0 ? noise(rng) : 0.0;
    const double t_far = far_z / d_s.z();

    if (u_outlier < c.outlier_rate) {
      // A multiple reflection: the camera sees a spot somewhere on this column's line of sight.
      const double z = near_z + (far_z - near_z) * u_outlier_z;
      profile.points[i] = (d_s * (z / d_s.z())).cast<float>();
      ++profile.valid;
      ++profile.outliers;
      continue;
    }
    const Eigen::Vector3d d_w = R * d_s;
    const auto hit = scene.intersect(emitter, d_w, t_far);
    if (!hit) continue;  // nothing lit within range
    const double z = hit->distance * d_s.z();
    if (z < near_z || z > far_z) continue;  // outside the measuring range
    const Eigen::Vector3d p = emitter + d_w * hit->distance;
    const Eigen::Vector3d to_camera = camera - p;
    const double camera_distance = to_camera.norm();
    const double cos_camera = hit->normal.dot(to_camera) / camera_distance;
    if (cos_camera <= 0) continue;  // the camera sees the back of the surface
    if (scene.occluded(p + hit->normal * kSurfaceEps, to_camera, 0.0,
                       camera_distance - kSurfaceEps))
      continue;  // camera shadow
    const double laser_incidence = std::acos(std::min(1.0, -hit->normal.dot(d_w)));
    const double camera_incidence = std::acos(std::min(1.0, cos_camera));
    const double keep = (1.0 - ramp(laser_incidence, c.dropout_start_angle, c.dropout_full_angle)) *
                        (1.0 - ramp(camera_incidence, c.dropout_start_angle, c.dropout_full_angle));
    if (u_keep >= keep) {
      ++profile.dropouts;
      continue;
    }
    const double range = hit->distance + e_range;
    profile.points[i] = (d_s * range).cast<float>();
    ++profile.valid;
  }
  return profile;
}

}  // namespace cellmap::sim
