#include "stages/filtering/profile_spikes.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "pipeline/core/error.hpp"

namespace cellmap {
namespace {

/// One point of a profile in the sensor frame: the angle of its ray in the laser plane (seen from
/// the emitter, the sensor origin), its range (z) and its x. Range noise runs along the ray, so
/// it moves a point in range only, never in angle.
struct ProfilePoint {
  double along = 0.0;  ///< ray angle, rad
  double range = 0.0;
  std::size_t index = 0;  ///< in the cloud
  double x = 0.0;         ///< across the laser line (m)
};

enum class Verdict { Keep, Spike, Mixed };

/// The range a side of the run predicts at `along`: linear through its two points nearest the
/// run, or constant when it has one (or the two share a position). (Intersecting the ray with the
/// side's straight line in the laser plane would be exact for a plane, but at grazing incidence a
/// line through two noisy points is far less stable than range against angle.)
double extrapolate(const ProfilePoint& near, const ProfilePoint* far, double along) {
  if (far == nullptr || std::abs(near.along - far->along) < 1e-9) return near.range;
  const double slope = (near.range - far->range) / (near.along - far->along);
  return near.range + slope * (along - near.along);
}

/// Judges the run [begin, end) of a piece that has at least one point on each side.
Verdict judge(const std::vector<ProfilePoint>& piece, std::size_t begin, std::size_t end,
              double threshold) {
  const ProfilePoint& left = piece[begin - 1];
  const ProfilePoint* left_far = begin >= 2 ? &piece[begin - 2] : nullptr;
  const ProfilePoint& right = piece[end];
  const ProfilePoint* right_far = end + 1 < piece.size() ? &piece[end + 1] : nullptr;
  bool between = true;
  for (std::size_t m = begin; m < end; ++m) {
    const double from_left = extrapolate(left, left_far, piece[m].along);
    const double from_right = extrapolate(right, right_far, piece[m].along);
    const double r = piece[m].range;
    // It continues a side: that side's line, or (should the side's far point be an artefact
    // itself) its nearest point.
    if (std::abs(r - from_left) <= threshold || std::abs(r - from_right) <= threshold ||
        std::abs(r - left.range) <= threshold || std::abs(r - right.range) <= threshold)
      return Verdict::Keep;
    between = between && r > std::min(from_left, from_right) && r < std::max(from_left, from_right);
  }
  const double middle = 0.5 * (piece[begin].along + piece[end - 1].along);
  const bool continuous = std::abs(extrapolate(left, left_far, middle) -
                                   extrapolate(right, right_far, middle)) <= threshold;
  return !continuous && between ? Verdict::Mixed : Verdict::Spike;
}

}  // namespace

void ProfileSpikeOptions::validate() const {
  if (!(std::isfinite(threshold_m) && threshold_m > 0.0))
    throw ConfigError("must be > 0, got " + std::to_string(threshold_m),
                      Location{{}, {}, "threshold"});
  if (max_run < 1)
    throw ConfigError("must be >= 1, got " + std::to_string(max_run), Location{{}, {}, "max_run"});
  if (!(std::isfinite(max_gap_m) && max_gap_m > 0.0))
    throw ConfigError("must be > 0, got " + std::to_string(max_gap_m), Location{{}, {}, "max_gap"});
}

ProfileSpikeResult profileSpikes(const SensorCloud& cloud, const ProfileSpikeOptions& options) {
  options.validate();
  checkConsistent(cloud);
  ProfileSpikeResult result;

  // The points of each profile, by a counting sort on the profile index.
  std::vector<std::size_t> start(cloud.profiles.size() + 1, 0);
  for (const auto p : cloud.profile) ++start[p + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::size_t> order(cloud.size());
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < cloud.size(); ++i) order[fill[cloud.profile[i]]++] = i;
  }

  std::vector<bool> keep(cloud.size(), true);
  const auto max_run = static_cast<std::size_t>(options.max_run);
  std::vector<ProfilePoint> points;
  for (std::size_t k = 0; k < cloud.profiles.size(); ++k) {
    if (start[k] == start[k + 1]) continue;
    ++result.profiles;
    const Eigen::Isometry3d T_sensor_world = cloud.profiles[k].T_world_sensor.inverse();
    points.clear();
    for (std::size_t n = start[k]; n < start[k + 1]; ++n) {
      const Eigen::Vector3d s = T_sensor_world * cloud.points[order[n]].cast<double>();
      points.push_back({std::atan2(s.x(), s.z()), s.z(), order[n], s.x()});
    }
    std::sort(points.begin(), points.end(), [](const ProfilePoint& a, const ProfilePoint& b) {
      return a.along < b.along || (a.along == b.along && a.index < b.index);
    });

    // Pieces between gaps along the line; runs are judged inside a piece only.
    for (std::size_t b = 0; b < points.size();) {
      std::size_t e = b + 1;
      while (e < points.size() &&
             (points[e].along - points[e - 1].along) *
                     std::min(std::hypot(points[e].x, points[e].range),
                              std::hypot(points[e - 1].x, points[e - 1].range)) <=
                 options.max_gap_m)
        ++e;
      const std::vector<ProfilePoint> piece(points.begin() + static_cast<std::ptrdiff_t>(b),
                                            points.begin() + static_cast<std::ptrdiff_t>(e));
      b = e;
      if (piece.size() <= max_run) {
        if (!options.remove_isolated) continue;
        for (const ProfilePoint& q : piece) keep[q.index] = false;
        result.isolated += piece.size();
        continue;
      }
      std::vector<bool> marked(piece.size(), false);
      for (std::size_t j = 1; j + 1 < piece.size(); ++j) {
        if (marked[j]) continue;
        // Longest runs first: judged alone, the first point of a double spike would see its
        // twin as the surface on its right.
        for (std::size_t w = std::min(max_run, piece.size() - 1 - j); w >= 1; --w) {
          const Verdict v = judge(piece, j, j + w, options.threshold_m);
          if (v == Verdict::Keep) continue;
          for (std::size_t m = j; m < j + w; ++m) {
            marked[m] = true;
            keep[piece[m].index] = false;
          }
          (v == Verdict::Mixed ? result.mixed_pixels : result.spikes) += w;
          break;
        }
      }
    }
  }
  result.cloud = selectPoints(cloud, keep);
  return result;
}

}  // namespace cellmap
