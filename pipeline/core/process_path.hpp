#pragma once
/// A process path: the poses the tool center point must pass, segment by segment, each segment
/// with its tolerance (the paper's P_i, S(i-1,i), delta_i). Read from YAML by
/// pipeline/process_path_io.hpp.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace cellmap {

struct Waypoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, in the path's frame
  std::optional<Eigen::Quaterniond> orientation;       ///< tool orientation, if given
  double tolerance_m = 0.0;  ///< tolerance of the segment ending here (0 for the first)
};

struct ProcessPath {
  enum class Frame { Part, World };
  Frame frame = Frame::World;  ///< part: moved into the world by T_world_part
  std::vector<Waypoint> waypoints;

  [[nodiscard]] std::size_t segments() const {
    return waypoints.size() < 2 ? 0 : waypoints.size() - 1;
  }
  /// The path moved by T (e.g. T_world_part), orientations too; frame becomes World.
  [[nodiscard]] ProcessPath transformed(const Eigen::Isometry3d& T) const {
    ProcessPath out = *this;
    out.frame = Frame::World;
    const Eigen::Quaterniond q(T.rotation());
    for (auto& w : out.waypoints) {
      w.position = T * w.position;
      if (w.orientation) w.orientation = q * *w.orientation;
    }
    return out;
  }
};

[[nodiscard]] inline const char* frameName(ProcessPath::Frame f) {
  return f == ProcessPath::Frame::Part ? "part" : "world";
}

}  // namespace cellmap
