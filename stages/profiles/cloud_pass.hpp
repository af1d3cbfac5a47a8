#pragma once
/// Loading a world-cloud pass (dataset.yaml `cloud:`, datasets/README.md) into a SensorCloud:
/// world points, and their origins as profiles. Consecutive points with the same origin (or the
/// same time on a trajectory) share one ProfileInfo, so cellmap's own cloud.pcd (one origin per
/// profile) stays as compact as its profiles were; a cloud whose every point has its own origin
/// costs one ProfileInfo (~140 bytes) per point.
#include <cstddef>
#include <string>

#include "pipeline/core/sensor_cloud.hpp"
#include "stages/profiles/dataset.hpp"
#include "stages/profiles/load.hpp"

namespace cellmap {

/// The farthest apart two points of a robot cell's cloud can lie: a cloud spanning more is read
/// in the wrong units (mm as m).
inline constexpr double kMaxCloudSpan_m = 1000.0;

/// How a world-cloud pass is checked, and what the messages name.
struct CloudPassCheck {
  RangeWindow range = kDefaultRange;   ///< |point - origin| must lie within it where origins exist
  std::string range_from = "default";  ///< where the window came from, for the message
  ImplausibleRays implausible_rays = ImplausibleRays::Refuse;
  std::string units_key = "sensor.units";  ///< what sets the units (dataset.yaml key or option)
  std::string time_key = "time_field";     ///< what names the time field
  std::string refuse_hint = "or set profiles.load implausible_rays: drop or keep";
  /// `origins: per_point` on a file without vp_x vp_y vp_z loads as `none` instead of being
  /// refused (`cellmap import cloud` without an origin option: the file decides).
  bool per_point_if_present = false;
};

/// What a world-cloud pass says about its rays, as SensorCloud::origins.
[[nodiscard]] RayOrigins rayOriginsOf(CloudOrigins origins);

/// Appends pass `pass_index` (a cloud pass) of the dataset to `cloud`: its name, its profiles
/// (origins grouped as above; `none`: one profile with an identity pose) and its finite points
/// in m. Does not change cloud.origins (the caller combines the passes'). Throws InputError
/// naming the file (and point, key or option) for an unreadable cloud, origins the file lacks, a
/// point whose time the trajectory does not cover, a cloud spanning more than kMaxCloudSpan_m
/// (naming check.units_key) or, with implausible_rays: refuse, rays outside the range window.
/// `loaded`, if given, receives the origins the pass was loaded with (see per_point_if_present).
[[nodiscard]] PassLoadStats loadCloudPass(const Dataset& dataset, std::size_t pass_index,
                                          const CloudPassCheck& check, SensorCloud& cloud,
                                          CloudOrigins* loaded = nullptr);

}  // namespace cellmap
