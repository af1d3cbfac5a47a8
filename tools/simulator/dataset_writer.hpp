#pragma once
/// Writing a simulated recording as a dataset folder (datasets/README.md), one file at a time
/// through pipeline/atomic_file.hpp.
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/core/geometry.hpp"
#include "tools/simulator/line_laser_sensor.hpp"
#include "tools/simulator/mesh.hpp"
#include "tools/simulator/scene_config.hpp"

namespace cellmap::sim {

/// One recorded pass: what the sensor and the robot logged, and the truth behind it.
struct SimulatedPass {
  std::string name;
  std::vector<Profile> profiles;               ///< row r = profile r
  std::vector<double> stamps;                  ///< s, sensor clock, one per profile
  std::vector<StampedPose> robot_log;          ///< T_world_flange as reported, robot clock
  std::vector<StampedPose> true_sensor_poses;  ///< T_world_sensor as it was, sensor clock
  Pose flange_error = Pose::Identity();        ///< T_world_flange_true = reported * flange_error
};

/// A whole recording.
struct SimulatedDataset {
  std::vector<SimulatedPass> passes;
  TriangleMesh part_mesh;                ///< in the part frame, m (empty: no part)
  Pose T_world_part = Pose::Identity();  ///< truth
  Pose T_world_part_nominal = Pose::Identity();
};

/// An organized PCD (binary_compressed): width = points per profile, height = profiles, x y z in m.
void writeProfilesPcd(const std::filesystem::path& path, const std::vector<Profile>& profiles,
                      std::size_t points_per_profile);
/// stamps.csv: `index,time,encoder`, encoder 0.
void writeStampsCsv(const std::filesystem::path& path, const std::vector<double>& stamps);
/// A TUM trajectory: `t x y z qx qy qz qw`, with a comment line on top.
void writeTum(const std::filesystem::path& path, const std::vector<StampedPose>& poses,
              const std::string& comment);

/// Writes the dataset folder: dataset.yaml, per pass profiles.pcd, stamps.csv and poses.tum,
/// part/part.stl, part/nominal_pose.yaml, process_path.yaml, ground_truth.yaml with
/// ground_truth/<pass>.tum, README.md. The folder is committed whole (pipeline/output_folder.hpp):
/// existing files of the same names are replaced, the folder's other files stay; another process
/// writing the folder stops this one with an OutputError.
void writeDataset(const SceneConfig& scene, const SimulatedDataset& data,
                  const std::filesystem::path& out_dir);

}  // namespace cellmap::sim
