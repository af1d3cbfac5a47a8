#pragma once
/// Tiny scenes for the simulator tests: a few cuboids and a short pass, so each test runs in well
/// under a second.
#include <Eigen/Geometry>
#include <filesystem>
#include <string>

#include "tests/support/test_support.hpp"
#include "tools/simulator/line_laser_sensor.hpp"
#include "tools/simulator/mesh_gen.hpp"

namespace cellmap::sim::test {

/// The sensor looking straight down (z_s = −z_w) at `position`, its line along world x.
inline Pose lookingDown(const Eigen::Vector3d& position) {
  Pose T = Pose::Identity();
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d::UnitX();
  R.col(2) = -Eigen::Vector3d::UnitZ();
  R.col(1) = R.col(2).cross(R.col(0));
  T.linear() = R;
  T.translation() = position;
  return T;
}

/// A small noiseless sensor: 400 points over 0.4 m, measuring 0.2 … 0.5 m.
inline LineLaserConfig smallSensor() {
  LineLaserConfig c;
  c.points_per_profile = 400;
  c.field_width = 0.4;
  c.standoff = 0.35;
  c.measuring_range = 0.3;
  c.range_noise = 0.0;
  c.outlier_rate = 0.0;
  return c;
}

inline TriangleMesh cuboid(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh m;
  appendCuboid(m, lo, hi);
  return m;
}

/// Writes a tiny scene into dir: a floor, a 200 x 150 x 80 mm block as the part, two short
/// passes; `extra` is appended inside the robot map (e.g. a pose error).
inline std::filesystem::path writeTinyScene(const std::filesystem::path& dir, unsigned seed,
                                            const std::string& robot_extra = "") {
  writeStl(dir / "floor.stl", makeFloor(2.0));
  writeStl(dir / "block.stl", cuboid({-0.1, -0.075, 0.0}, {0.1, 0.075, 0.08}));
  cellmap::test::writeFile(dir / "path.yaml",
                           "frame: part\nunits: m\nwaypoints:\n"
                           "  - {position: [-0.1, 0.0, 0.1]}\n"
                           "  - {position: [0.1, 0.0, 0.1], tolerance: 0.002}\n");
  const std::string yaml =
      "format: cellmap-scene/1\n"
      "name: tiny\n"
      "seed: " +
      std::to_string(seed) +
      "\n"
      "meshes:\n"
      "  floor: {file: floor.stl, units: m}\n"
      "  block:\n"
      "    file: block.stl\n"
      "    units: m\n"
      "    T_world_block: {position: [0.01, 0.02, 0.0], orientation: [0, 0, 0.0871557, "
      "0.9961947]}\n"
      "part:\n"
      "  mesh: block\n"
      "  nominal_pose: {position: [0.0, 0.0, 0.0], orientation: [0, 0, 0, 1]}\n"
      "  process_path: path.yaml\n"
      "sensor:\n"
      "  points_per_profile: 64\n"
      "  field_width: 300 mm\n"
      "  standoff: 350 mm\n"
      "  measuring_range: 300 mm\n"
      "  triangulation_angle: 25 deg\n"
      "  profile_rate_hz: 500\n"
      "  range_noise: 0.1 mm\n"
      "  outlier_rate: 0.01\n"
      "robot:\n"
      "  T_flange_sensor: {position: [0.0, 0.01, 0.1], orientation: [0, 0, 0.7071068, 0.7071068]}\n"
      "  pose_rate_hz: 250\n"
      "  time_offset: 0.0137\n"
      "  sensor_clock_start: 1000.0\n" +
      robot_extra +
      "passes:\n"
      "  - name: forward\n"
      "    sweep: line\n"
      "    start: [-0.15, 0.0, 0.4]\n"
      "    end: [0.15, 0.0, 0.4]\n"
      "    speed_mm_s: 1000\n"
      "    sensor_z: [0, 0, -1]\n"
      "    sensor_x: [0, 1, 0]\n"
      "  - name: around\n"
      "    sweep: arc\n"
      "    start: [0.3, 0.0, 0.4]\n"
      "    center: [0.0, 0.0, 0.4]\n"
      "    axis: [0, 0, 1]\n"
      "    angle: 60 deg\n"
      "    speed_mm_s: 1000\n"
      "    sensor_z: [-0.5, 0, -0.866]\n"
      "    sensor_x: [-1, 0, 0]\n";
  return cellmap::test::writeFile(dir / "scene.yaml", yaml);
}

}  // namespace cellmap::sim::test
