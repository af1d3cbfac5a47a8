#include "stages/profiles/ray_check.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace cellmap {

std::string RayCheck::number(double metres, int mm_decimals) const {
  if (unit_ == Unit::Millimetre) {
    double mm = metres * 1e3;
    if (std::abs(mm) < 0.5 * std::pow(10.0, -mm_decimals)) mm = 0.0;  // no "-0.000"
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", mm_decimals, mm);
    return buf;
  }
  std::ostringstream s;
  s.precision(6);
  s << metres;
  return s.str();
}

std::string RayCheck::length(double metres, int mm_decimals) const {
  return number(metres, mm_decimals) + (unit_ == Unit::Millimetre ? " mm" : " m");
}

bool RayCheck::plausible(const Eigen::Vector3d& p, std::size_t profile, std::size_t column) {
  const auto where = [&] {
    return "profile " + std::to_string(profile) + ", " + column_word_ + " " +
           std::to_string(column);
  };
  if (!(p.z() > 0.0)) {
    if (behind_++ == 0) first_behind_ = where() + ", z = " + length(p.z(), 3);
    return false;
  }
  const double r2 = p.squaredNorm();
  if (!(r2 >= window_.min_m * window_.min_m && r2 <= window_.max_m * window_.max_m)) {
    if (outside_++ == 0)
      first_outside_ = where() + ", " + length(std::sqrt(r2), 3) + " from the sensor";
    return false;
  }
  return true;
}

bool RayCheck::inRange(const Eigen::Vector3d& ray, std::size_t point) {
  const double r2 = ray.squaredNorm();
  if (r2 >= window_.min_m * window_.min_m && r2 <= window_.max_m * window_.max_m) return true;
  if (outside_++ == 0)
    first_outside_ =
        column_word_ + " " + std::to_string(point) + ", " + length(std::sqrt(r2), 3) + " from it";
  return false;
}

std::string RayCheck::finding(const std::string& pass, std::size_t points,
                              const std::string& range_from) const {
  std::string why = "pass '" + pass + "': " + std::to_string(behind_ + outside_) + " of " +
                    std::to_string(points) +
                    " points make no physical sense as rays from their sensor:";
  if (behind_)
    why += " " + std::to_string(behind_) + " lie behind it (sensor-frame z <= 0; the first at " +
           first_behind_ + ")";
  if (behind_ && outside_) why += " and";
  if (outside_) {
    // The window as the user gave it: "[0.01 m, 10 m]" (dataset.yaml, profiles.load) or
    // "[10.0, 50.0] mm" (--range).
    const std::string range =
        unit_ == Unit::Millimetre
            ? "[" + number(window_.min_m, 1) + ", " + number(window_.max_m, 1) + "] mm"
            : "[" + length(window_.min_m, 0) + ", " + length(window_.max_m, 0) + "]";
    why += " " + std::to_string(outside_) + " lie outside its range " + range + " (" + range_from +
           "; the first at " + first_outside_ + ")";
  }
  return why;
}

}  // namespace cellmap
