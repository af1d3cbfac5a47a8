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

namespace {
/// Whether a ray of squared length `r2` ends within the window; counts the first one outside and
/// remembers `describe(length)` for it (built only then: this runs for every point).
template <class Describe>
bool withinWindow(const RangeWindow& w, double r2, std::size_t& outside, std::string& first,
                  Describe describe) {
  if (r2 >= w.min_m * w.min_m && r2 <= w.max_m * w.max_m) return true;
  if (outside++ == 0) first = describe(std::sqrt(r2));
  return false;
}
}  // namespace

bool RayCheck::plausible(const Eigen::Vector3d& p, std::size_t profile, std::size_t column) {
  const auto where = [&] {
    return "profile " + std::to_string(profile) + ", " + column_word_ + " " +
           std::to_string(column);
  };
  if (!(p.z() > 0.0)) {
    if (behind_++ == 0) first_behind_ = where() + ", z = " + length(p.z(), 3);
    return false;
  }
  return withinWindow(window_, p.squaredNorm(), outside_, first_outside_,
                      [&](double d) { return where() + ", " + length(d, 3) + " from the sensor"; });
}

bool RayCheck::inRange(const Eigen::Vector3d& ray, std::size_t point) {
  return withinWindow(window_, ray.squaredNorm(), outside_, first_outside_, [&](double d) {
    return column_word_ + " " + std::to_string(point) + ", " + length(d, 3) + " from it";
  });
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
