#pragma once
/// The one rule for a point that makes no physical sense as the end of a ray from its sensor:
/// behind the sensor (sensor-frame z <= 0) or outside its range window. profiles.load applies it
/// to every pass it reads; `cellmap import` applies it before it writes a dataset folder.
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "stages/profiles/dataset.hpp"

namespace cellmap {

/// Counts the points of a pass whose ray from the sensor origin makes no physical sense, and
/// remembers the first of each kind.
class RayCheck {
 public:
  /// How a message writes lengths: the loader's datasets are in m, the importers' vendor files
  /// and their --range in mm.
  enum class Unit { Metre, Millimetre };

  /// `column_word` is what the messages call a point's index within its profile: "column" of an
  /// organized PCD, "point" of a vendor's table.
  explicit RayCheck(RangeWindow window, Unit unit = Unit::Metre, std::string column_word = "column")
      : window_(window), unit_(unit), column_word_(std::move(column_word)) {}

  /// Whether a finite point (sensor frame, m) is a plausible return; counts it if not.
  /// `profile` and `column` name it in the message.
  bool plausible(const Eigen::Vector3d& p_sensor_m, std::size_t profile, std::size_t column);

  /// The range window alone, for a world cloud without a sensor frame (where "behind the
  /// sensor" is undefined): whether |ray| (point - origin, m) lies within it; counts it if not.
  /// `point` names it in the message.
  bool inRange(const Eigen::Vector3d& ray_m, std::size_t point);

  [[nodiscard]] std::size_t behind() const { return behind_; }
  [[nodiscard]] std::size_t outside() const { return outside_; }
  [[nodiscard]] bool any() const { return behind_ + outside_ > 0; }

  /// What was found, as the start of one refusal line ("pass 'P': N of M points make no physical
  /// sense as rays from their sensor: ... (RANGE_FROM; the first at ...)"); the caller adds what
  /// the user can do. `range_from` says where the window came from.
  [[nodiscard]] std::string finding(const std::string& pass, std::size_t points,
                                    const std::string& range_from) const;

 private:
  /// A length in the message's unit, without it (mm with `mm_decimals` decimals), and with it.
  [[nodiscard]] std::string number(double metres, int mm_decimals) const;
  [[nodiscard]] std::string length(double metres, int mm_decimals) const;

  RangeWindow window_;
  Unit unit_;
  std::string column_word_;
  std::size_t behind_ = 0;   ///< sensor-frame z <= 0
  std::size_t outside_ = 0;  ///< in front, but nearer than min or farther than max
  std::string first_behind_, first_outside_;
};

}  // namespace cellmap
