#include "pipeline/core/sensor_cloud.hpp"

#include "pipeline/core/error.hpp"

namespace cellmap {

const char* rayOriginsName(RayOrigins origins) {
  switch (origins) {
    case RayOrigins::SensorPoses:
      return "sensor poses";
    case RayOrigins::OriginsOnly:
      return "origins only";
    case RayOrigins::None:
      return "none";
  }
  return "none";
}

void requireOrigins(const SensorCloud& cloud, const std::string& stage, const std::string& what,
                    const std::string& instead) {
  if (cloud.hasOrigins()) return;
  std::string passes;
  for (const auto& p : cloud.passes) passes += (passes.empty() ? "'" : ", '") + p + "'";
  throw InputError("the cloud (pass " + passes +
                   ") has no sensor origins (a world cloud imported without them), and " + stage +
                   " " + what + "; " + instead +
                   ", or give origins at import (cellmap import cloud: vp_x vp_y vp_z in the "
                   "file, --trajectory or --origin); origins are never invented");
}

SensorCloud selectPoints(const SensorCloud& cloud, const std::vector<bool>& keep) {
  SensorCloud out;
  out.passes = cloud.passes;
  out.origins = cloud.origins;
  out.profiles = cloud.profiles;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!keep[i]) continue;
    out.points.push_back(cloud.points[i]);
    out.profile.push_back(cloud.profile[i]);
    if (cloud.hasIntensity()) out.intensity.push_back(cloud.intensity[i]);
  }
  return out;
}

void checkConsistent(const SensorCloud& cloud) {
  if (cloud.profile.size() != cloud.points.size())
    throw Error("cloud has " + std::to_string(cloud.points.size()) + " points but " +
                std::to_string(cloud.profile.size()) + " profile indices");
  if (cloud.hasIntensity() && cloud.intensity.size() != cloud.points.size())
    throw Error("cloud has " + std::to_string(cloud.points.size()) + " points but " +
                std::to_string(cloud.intensity.size()) + " intensities");
  for (const auto p : cloud.profile)
    if (p >= cloud.profiles.size())
      throw Error("point refers to profile " + std::to_string(p) + " of " +
                  std::to_string(cloud.profiles.size()));
  for (const auto& info : cloud.profiles)
    if (info.pass >= cloud.passes.size())
      throw Error("profile refers to pass " + std::to_string(info.pass) + " of " +
                  std::to_string(cloud.passes.size()));
}

}  // namespace cellmap
