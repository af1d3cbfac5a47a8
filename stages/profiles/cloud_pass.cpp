#include "stages/profiles/cloud_pass.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "stages/profiles/point_file.hpp"
#include "stages/profiles/ray_check.hpp"

namespace cellmap {

namespace {

std::string number(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

/// Refuses a cloud that spans more than any robot cell: the units are wrong.
void checkSpan(const PointFile& f, const std::string& units, const std::string& units_key,
               const Location& at) {
  Eigen::Vector3d lo = f.points.front(), hi = f.points.front();
  for (const auto& p : f.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double span = (hi - lo).maxCoeff();
  if (span <= kMaxCloudSpan_m) return;
  std::ostringstream msg;
  msg.precision(6);
  msg << "the cloud spans " << span << " m read in " << units
      << ": more than the 1 km any robot cell spans; are its coordinates in mm? check "
      << units_key;
  throw InputError(msg.str(), at);
}

}  // namespace

RayOrigins rayOriginsOf(CloudOrigins origins) {
  switch (origins) {
    case CloudOrigins::Trajectory:
      return RayOrigins::SensorPoses;
    case CloudOrigins::PerPoint:
    case CloudOrigins::Fixed:
      return RayOrigins::OriginsOnly;
    case CloudOrigins::None:
      return RayOrigins::None;
  }
  return RayOrigins::None;
}

PassLoadStats loadCloudPass(const Dataset& dataset, std::size_t pass_index,
                            const CloudPassCheck& check, SensorCloud& cloud, CloudOrigins* loaded) {
  const auto start = std::chrono::steady_clock::now();
  const PassSpec& pass = dataset.passes[pass_index];
  const CloudPassSpec& spec = *pass.cloud;
  const std::string key = "passes[" + std::to_string(pass_index) + "] (" + pass.name + ")";
  const Location at{spec.file.string(), {}, key + ".cloud"};

  // The trajectory first: it is small, and a bad one should fail before the cloud is read.
  Trajectory trajectory;
  if (spec.origins == CloudOrigins::Trajectory) trajectory = readTumTrajectory(spec.trajectory);

  PointFileOptions read;
  read.scale = dataset.sensor.scale_to_m;
  if (spec.origins == CloudOrigins::Trajectory) read.time_field = spec.time_field;
  read.time_key = check.time_key;
  const PointFile f = readPointFile(spec.file, read);
  CloudOrigins origins = spec.origins;
  if (origins == CloudOrigins::PerPoint && f.origins.empty()) {
    if (!check.per_point_if_present)
      throw InputError("origins: per_point, but the cloud has no fields vp_x vp_y vp_z", at);
    origins = CloudOrigins::None;
  }
  if (loaded) *loaded = origins;
  checkSpan(f, dataset.sensor.units, check.units_key, at);

  const auto pass_id = static_cast<std::uint32_t>(cloud.passes.size());
  cloud.passes.push_back(pass.name);
  PassLoadStats stats;
  stats.name = pass.name;
  stats.points_read = f.slots;

  RayCheck rays(check.range, RayCheck::Unit::Metre, "point");
  std::size_t implausible_dropped = 0;
  const std::size_t first_profile = cloud.profiles.size();
  cloud.reserve(cloud.size() + f.points.size());
  // Opens a profile when the origin (or time) differs from the last one's.
  const auto profileFor = [&](const Pose& T_world_sensor, double stamp, bool same_as_last) {
    if (!same_as_last || cloud.profiles.size() == first_profile) {
      ProfileInfo info;
      info.pass = pass_id;
      info.index = static_cast<std::uint32_t>(cloud.profiles.size() - first_profile);
      info.stamp = stamp;
      info.T_world_sensor = T_world_sensor;
      cloud.profiles.push_back(info);
    }
    return static_cast<std::uint32_t>(cloud.profiles.size() - 1);
  };

  for (std::size_t k = 0; k < f.points.size(); ++k) {
    const Eigen::Vector3d& p = f.points[k];
    std::uint32_t profile = 0;
    bool has_origin = true;
    switch (origins) {
      case CloudOrigins::PerPoint: {
        Pose T = Pose::Identity();
        T.translation() = f.origins[k];
        profile = profileFor(T, 0.0, k > 0 && f.origins[k] == f.origins[k - 1]);
        break;
      }
      case CloudOrigins::Trajectory: {
        const double t = f.times[k];
        const bool same = k > 0 && t == f.times[k - 1];
        if (!same && !trajectory.covers(t))
          throw InputError(
              "pass '" + pass.name + "' point " + std::to_string(f.index[k]) + ": its time " +
                  number(t) + " s (field " + spec.time_field + ") lies outside the trajectory [" +
                  number(trajectory.startTime()) + ", " + number(trajectory.endTime()) + "] s of " +
                  spec.trajectory.string() + "; poses are interpolated, never extrapolated",
              at);
        profile =
            same ? profileFor(Pose::Identity(), t, true) : profileFor(trajectory.at(t), t, false);
        break;
      }
      case CloudOrigins::Fixed: {
        Pose T = Pose::Identity();
        T.translation() = spec.origin_m;
        profile = profileFor(T, 0.0, true);
        break;
      }
      case CloudOrigins::None:
        profile = profileFor(Pose::Identity(), 0.0, true);
        has_origin = false;
        break;
    }
    if (has_origin && !rays.inRange(p - cloud.profiles[profile].origin(), f.index[k]) &&
        check.implausible_rays == ImplausibleRays::Drop) {
      ++implausible_dropped;
      continue;
    }
    const Eigen::Vector3f q = p.cast<float>();
    if (!q.allFinite()) continue;  // overflow to float: as unusable as no return
    cloud.push(q, profile);
    ++stats.points_kept;
  }
  stats.profiles = cloud.profiles.size() - first_profile;
  stats.points_outside_range = rays.outside();
  if (check.implausible_rays == ImplausibleRays::Refuse && rays.any())
    throw InputError(rays.finding(pass.name, f.points.size(), check.range_from) +
                         "; check the origins (origins: " + cloudOriginsName(origins) +
                         ") and the units, " + check.refuse_hint,
                     at);
  stats.points_dropped = stats.points_read - stats.points_kept - implausible_dropped;
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace cellmap
