#pragma once
/// The scene YAML of the simulator: meshes with poses, the part, the sensor, the robot and its
/// passes. Paths inside are relative to the YAML's folder. Unknown keys are errors.
///
/// ```yaml
/// format: cellmap-scene/1          # optional
/// name: box_on_pallet
/// description: "..."              # optional, copied into the dataset's README
/// seed: 42
/// meshes:                          # name -> file, units of its vertices, its pose in the world
///   box:
///     file: box.stl
///     units: m                     # or mm, ...
///     T_world_box: {position: [0, 0, 0.144], orientation: [0, 0, 0, 1]}
/// part:                            # optional: which mesh is the workpiece
///   mesh: box
///   nominal_pose: {position: [...], orientation: [...]}  # the cell layout's; default: the truth
///   process_path: process_path.yaml                     # optional, in the part frame
/// sensor:                          # every key optional; LineLaserConfig has the defaults
///   points_per_profile: 1280
///   field_width: 300 mm
///   standoff: 400 mm
///   measuring_range: 300 mm
///   triangulation_angle: 25 deg
///   baseline: 0 mm                 # 0: standoff * tan(triangulation_angle)
///   profile_rate_hz: 500
///   range_noise: 0.1 mm
///   dropout_start_angle: 70 deg
///   dropout_full_angle: 85 deg
///   outlier_rate: 0.0005
///   vendor: cellmap-sim
///   model: line-laser 1280
/// robot:
///   T_flange_sensor: {position: [0, 0, 0.1], orientation: [0, 0, 0, 1]}
///   pose_rate_hz: 250              # the robot's pose log
///   time_offset: 0.0137            # s: robot time = sensor time + time_offset
///   sensor_clock_start: 1000.0     # s: sensor time of the first profile
///   pass_gap: 1.0                  # s from the last profile of a pass to the next's first
///   pose_log_margin: 0.1           # s of pose log before the first, after the last profile
///   pose_error: {translation: 0.5 mm, rotation: 0.05 deg}   # per pass, seeded direction
/// passes:
///   - name: pass_0
///     sweep: line                  # or arc
///     start: [x, y, z]             # m: sensor origin at the start
///     end: [x, y, z]               # line: sensor origin at the end
///     center: [x, y, z]            # arc: a point on the axis
///     axis: [0, 0, 1]              # arc: rotation axis
///     angle: 90 deg                # arc: swept angle
///     speed_mm_s: 500
///     sensor_z: [0, 0, -1]         # the range direction in the world at the start
///     sensor_x: [0, 1, 0]          # the laser line direction (made orthogonal to sensor_z)
///     # or instead of sensor_z / sensor_x: orientation: [qx, qy, qz, qw]
/// ```
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/error.hpp"
#include "pipeline/core/geometry.hpp"
#include "tools/simulator/line_laser_sensor.hpp"
#include "tools/simulator/robot_pass.hpp"

namespace cellmap::sim {

/// One mesh of the scene.
struct MeshEntry {
  std::string name;
  std::filesystem::path file;  ///< resolved against the scene YAML's folder
  double scale = 1.0;          ///< vertex units → m
  Pose T_world_mesh = Pose::Identity();
};

/// The workpiece.
struct PartConfig {
  std::string mesh;                          ///< name of a mesh in `meshes`
  std::optional<Pose> T_world_part_nominal;  ///< the cell layout's pose; absent: the truth
  std::filesystem::path process_path;        ///< empty: none
};

/// The robot and its clock.
struct RobotConfig {
  Pose T_flange_sensor = Pose::Identity();  ///< hand-eye calibration (m)
  double pose_rate_hz = 250.0;              ///< rate of the pose log
  double time_offset = 0.0;                 ///< s: robot time = sensor time + time_offset
  double sensor_clock_start = 1000.0;       ///< s: sensor time of the first profile
  double pass_gap = 1.0;                    ///< s between passes
  /// s of pose log before the first and after the last profile (at least one pose period).
  double pose_log_margin = 0.1;
  double pose_error_translation = 0.0;  ///< m: per-pass flange error magnitude
  double pose_error_rotation = 0.0;     ///< rad: per-pass flange error magnitude
};

/// Everything a scene YAML says.
struct SceneConfig {
  std::filesystem::path file;  ///< the YAML it came from
  std::string name = "simulated";
  std::string description;
  unsigned seed = 0;
  std::vector<MeshEntry> meshes;
  std::optional<PartConfig> part;
  std::string sensor_vendor = "cellmap-sim";
  std::string sensor_model;  ///< empty: "line-laser <points_per_profile>"
  LineLaserConfig sensor;
  RobotConfig robot;
  std::vector<SweepConfig> passes;
  /// The most rays (profiles x points_per_profile over all passes) the scene may make; a longer
  /// or slower pass is refused before anything is simulated. YAML key `max_rays`.
  double max_rays = kDefaultMaxRays;

  static constexpr double kDefaultMaxRays = 50e6;
};

/// Reads and checks a scene YAML. Throws InputError/ConfigError naming file, line and key for an
/// unknown key, a wrong value, a missing mesh file or a part naming no mesh.
[[nodiscard]] SceneConfig loadSceneConfig(const std::filesystem::path& scene_yaml);

}  // namespace cellmap::sim
