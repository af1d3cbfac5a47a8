#pragma once
/// One Embree 3 ray, set up the same way wherever cellmap casts rays (the simulator's sensor, the
/// part model's opening fill): header only, for targets that link Embree themselves.
#include <embree3/rtcore.h>

#include <Eigen/Core>
#include <limits>

namespace cellmap {

/// A ray origin + t * direction for t in [tnear, tfar], with no hit recorded yet.
inline RTCRayHit embreeRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                           double tnear, double tfar) {
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(direction.x());
  rh.ray.dir_y = static_cast<float>(direction.y());
  rh.ray.dir_z = static_cast<float>(direction.z());
  rh.ray.tnear = static_cast<float>(tnear);
  rh.ray.tfar = static_cast<float>(tfar);
  rh.ray.mask = std::numeric_limits<unsigned>::max();
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

}  // namespace cellmap
