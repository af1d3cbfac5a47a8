#pragma once
/// The description of one recorded scan: `dataset.yaml` parsed and checked (datasets/README.md).
/// Reading it touches no profile data; loadDataset() (load.hpp) reads the passes.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/geometry.hpp"

namespace cellmap {

/// What the poses in a pass's `poses.tum` are.
enum class PoseFrame {
  Flange,  ///< T_world_flange: composed with calibration.T_flange_sensor
  Sensor,  ///< T_world_sensor: used as is
};

/// Where a return of a line-laser sensor can lie: in front of the sensor (sensor-frame z > 0, the
/// range direction) at a distance from the sensor origin within [min_m, max_m].
struct RangeWindow {
  double min_m = 0.0;
  double max_m = 0.0;
};

/// The range window when neither dataset.yaml's sensor.range nor profiles.load's range gives
/// one: 10 mm to 10 m holds every line-laser profile sensor made (their ranges lie within
/// 20 mm - 3 m), and refuses the rays of a sensor origin put on the profile itself.
inline constexpr RangeWindow kDefaultRange{0.01, 10.0};

/// `sensor:` of dataset.yaml.
struct SensorSpec {
  std::string vendor;  ///< free text (may be empty)
  std::string model;   ///< free text (may be empty)
  std::size_t points_per_profile =
      0;                             ///< the width of every profiles.pcd; 0 without profile passes
  std::string units = "m";           ///< units of the PCD coordinates as written: "m" or "mm"
  double scale_to_m = 1.0;           ///< factor from the PCD coordinates to metres
  std::optional<RangeWindow> range;  ///< `range: [min, max]` (lengths with units), if given
};

/// `calibration:` of dataset.yaml.
struct CalibrationSpec {
  PoseFrame poses = PoseFrame::Flange;  ///< what poses.tum holds
  std::optional<Pose>
      T_flange_sensor;         ///< hand-eye calibration (m); required for Flange, unused for Sensor
  double time_offset_s = 0.0;  ///< robot time = sensor time + time_offset_s
};

/// Where the rays of a world-cloud pass came from (`origins:`).
enum class CloudOrigins {
  PerPoint,    ///< "per_point": the file's vp_x vp_y vp_z (as export.cloud writes them)
  Trajectory,  ///< "trajectory": T_world_sensor from a TUM file at each point's time field
  Fixed,       ///< "fixed": one sensor position for every point
  None,        ///< "none": unknown; only stages that cast no rays run on it
};

/// "per_point", "trajectory", "fixed", "none".
[[nodiscard]] const char* cloudOriginsName(CloudOrigins origins);

/// A world-frame cloud pass (`cloud:` instead of profiles/stamps/poses).
struct CloudPassSpec {
  std::filesystem::path file;  ///< .pcd or .ply: x y z in the world frame, sensor.units
  CloudOrigins origins = CloudOrigins::None;
  std::filesystem::path trajectory;  ///< Trajectory: a TUM file of T_world_sensor (m)
  std::string time_field;            ///< Trajectory: the per-point time field (s, the TUM's clock)
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();  ///< Fixed: the sensor position (world, m)
};

/// One entry of `passes:`; paths resolved against the dataset folder. A pass is either organized
/// profiles (profiles, stamps, poses) or a world cloud (`cloud`).
struct PassSpec {
  std::string name;                    ///< a folder name, unique within the dataset
  std::filesystem::path profiles;      ///< organized PCD
  std::filesystem::path stamps;        ///< stamps.csv
  std::filesystem::path poses;         ///< poses.tum
  std::optional<CloudPassSpec> cloud;  ///< set for a world-cloud pass (then the three are empty)
};

/// Optional `part:` of dataset.yaml.
struct PartSpec {
  std::filesystem::path mesh;                         ///< CAD mesh in the part frame
  std::string units = "m";                            ///< units of the mesh vertices: "m" or "mm"
  double scale_to_m = 1.0;                            ///< factor from mesh units to metres
  std::optional<std::filesystem::path> nominal_pose;  ///< YAML with T_world_part
};

/// A parsed dataset.yaml. Every referenced file exists (checked when read).
struct Dataset {
  std::filesystem::path folder;  ///< the folder holding dataset.yaml
  std::filesystem::path yaml;    ///< dataset.yaml itself
  std::string format;            ///< "cellmap-dataset/1"
  std::string name;              ///< `name:`, or the folder name when absent
  SensorSpec sensor;
  CalibrationSpec calibration;
  std::vector<PassSpec> passes;  ///< at least one
  std::optional<PartSpec> part;
  std::optional<std::filesystem::path> process_path;
  std::optional<std::filesystem::path> ground_truth;

  /// The index of the pass of that name, or nullopt.
  [[nodiscard]] std::optional<std::size_t> findPass(const std::string& pass_name) const;
};

/// The one format version this reader understands.
inline constexpr const char* kDatasetFormat = "cellmap-dataset/1";

/// Reads a dataset description from a folder (its dataset.yaml) or from the YAML file itself.
/// Paths inside are resolved against the YAML's folder. Throws InputError naming file, line and
/// key for a syntax error, an unknown or missing key, a wrong value, a duplicate pass name, or a
/// referenced file that does not exist.
[[nodiscard]] Dataset readDataset(const std::filesystem::path& folder_or_yaml);

}  // namespace cellmap
