#pragma once
/// Loading a dataset's passes into one world-frame SensorCloud: every profile gets its sensor pose
/// (the pose log interpolated to the profile's robot time, composed with the hand-eye calibration)
/// and every valid point is moved into the world. Missing returns (NaN) are dropped and counted.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/geometry.hpp"
#include "pipeline/core/sensor_cloud.hpp"
#include "stages/profiles/dataset.hpp"

namespace cellmap {

/// What loadDataset() does with points that make no physical sense as the end of a ray from
/// their sensor: behind it (sensor-frame z <= 0) or outside its range window.
enum class ImplausibleRays {
  Refuse,  ///< the load stops with the pass, the profile and the counts (default)
  Drop,    ///< such points are dropped and counted
  Keep,    ///< such points are kept as they are and counted (for map.endpoints: no rays)
};

/// Options of loadDataset().
struct LoadOptions {
  /// Names of the passes to load, in this order; empty loads every pass in dataset order.
  std::vector<std::string> passes;
  /// Keep the PCD's `intensity` field when it has one (false: the cloud carries no intensity).
  bool keep_intensity = true;
  /// The range window for every point; nullopt: dataset.yaml's sensor.range, else kDefaultRange.
  std::optional<RangeWindow> range;
  ImplausibleRays implausible_rays = ImplausibleRays::Refuse;
};

/// Counts of one loaded pass.
struct PassLoadStats {
  std::string name;                      ///< pass name
  std::size_t profiles = 0;              ///< rows of its PCD (= rows of stamps.csv)
  std::size_t points_read = 0;           ///< width * height of its PCD
  std::size_t points_kept = 0;           ///< finite points moved into the cloud
  std::size_t points_dropped = 0;        ///< points with a NaN coordinate (no return)
  std::size_t points_behind = 0;         ///< finite points with sensor-frame z <= 0
  std::size_t points_outside_range = 0;  ///< finite points in front, outside the range window
  std::size_t empty_profiles = 0;        ///< profiles without a single valid point
  bool has_intensity = false;            ///< the PCD had an intensity field
  double seconds = 0.0;                  ///< wall time of reading and transforming the pass
};

/// Counts of a whole load.
struct LoadStats {
  std::size_t profiles = 0;              ///< all profiles of the loaded passes
  std::size_t points_read = 0;           ///< all point slots of the PCDs
  std::size_t points_kept = 0;           ///< points in the cloud
  std::size_t points_dropped = 0;        ///< points with a NaN coordinate dropped (no return)
  std::size_t points_behind = 0;         ///< of every pass (kept or dropped: implausible_rays)
  std::size_t points_outside_range = 0;  ///< of every pass (kept or dropped: implausible_rays)
  RangeWindow range;                     ///< the range window used
  std::string range_from;  ///< where it came from: "profiles.load range", "sensor.range", "default"
  double seconds = 0.0;    ///< wall time of the whole load
  std::vector<PassLoadStats> passes;  ///< per loaded pass, in load order
};

/// The loaded cloud and what happened.
struct LoadResult {
  SensorCloud cloud;  ///< world frame; profiles in pass order, one per PCD row (empty ones too)
  LoadStats stats;
};

/// Called now and then with the number of profiles done and the total.
using LoadProgress = std::function<void(std::size_t profiles_done, std::size_t profiles_total)>;

/// Loads the passes of a dataset: for profile r of a pass, robot time
/// t = stamps[r].time + calibration.time_offset_s, T_world_flange = poses.at(t) (lerp + slerp,
/// never extrapolated), T_world_sensor = T_world_flange * T_flange_sensor (or the logged pose as
/// is for `poses: sensor`); each point p_sensor (sensor.units) goes to T_world_sensor * p_sensor.
/// Points with a NaN coordinate are no return: dropped and counted; an infinite coordinate is
/// refused. A point must lie in front of its sensor (sensor-frame z > 0) within the range window
/// (options.range, dataset.yaml's sensor.range, or kDefaultRange): otherwise its ray makes no
/// physical sense, and options.implausible_rays says what happens (by default the load is
/// refused, naming the pass, its first such profile and the counts). The cloud carries intensity
/// if every loaded PCD has an intensity field and options.keep_intensity is set (an intensity
/// that is not finite is refused).
/// Throws InputError naming file, line and key for malformed or inconsistent files (PCD width !=
/// points_per_profile, stamps rows != PCD height, a profile outside its pose log, ...), and
/// ConfigError for a pass name in options that the dataset does not have.
[[nodiscard]] LoadResult loadDataset(const Dataset& dataset, const LoadOptions& options = {},
                                     const LoadProgress& progress = {});

/// The indices of the passes `names` selects, in that order (empty: every pass in dataset
/// order). Throws ConfigError at key `passes` for a name the dataset lacks or one listed twice.
[[nodiscard]] std::vector<std::size_t> selectPasses(const Dataset& dataset,
                                                    const std::vector<std::string>& names);

/// What loadDataset() will return, known from dataset.yaml alone: a cloud without points that
/// holds the selected passes' names and the ray origins they will have (for the plan's
/// preflight: map.octomap on passes without origins is refused before any work).
[[nodiscard]] SensorCloud expectedCloud(const Dataset& dataset, const LoadOptions& options);

/// One row of a pass's stamps.csv.
struct ProfileStamp {
  std::uint32_t index = 0;   ///< profile index (= row)
  double time = 0.0;         ///< sensor time, s
  std::int64_t encoder = 0;  ///< encoder count, 0 without encoder
  int line = 0;              ///< 1-based line in the file, for error messages
};

/// Reads stamps.csv: header `index,time,encoder`, then one row per profile with index 0, 1, 2, ...
/// and strictly increasing time. Blank lines are skipped. Throws InputError with file:line.
[[nodiscard]] std::vector<ProfileStamp> readStamps(const std::filesystem::path& path);

/// Reads a TUM trajectory `t x y z qx qy qz qw` (`#` starts a comment, blank lines skipped),
/// normalizing the quaternions; stamps must increase strictly. Throws InputError with file:line.
[[nodiscard]] Trajectory readTumTrajectory(const std::filesystem::path& path);

}  // namespace cellmap
