#include "tools/simulator/dataset_writer.hpp"

#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/output_folder.hpp"
#include "pipeline/progress.hpp"
#include "pipeline/yaml_io.hpp"

namespace cellmap::sim {

namespace {

namespace fs = std::filesystem;

constexpr double kRadToDeg = 57.29577951308232;

std::string quoted(const std::string& s) {
  YAML::Emitter out;
  out << YAML::DoubleQuoted << s;
  return out.c_str();
}

std::string poseText(const Pose& T) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  emitPose(out, T);
  return out.c_str();
}

std::string fmt(double v, int decimals) {
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0.0;  // no "-0.000"
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string mm(double m) { return fmt(m * 1e3, 3) + " mm"; }
std::string deg(double rad) { return fmt(rad * kRadToDeg, 3) + " deg"; }

std::string sensorModel(const SceneConfig& scene) {
  return scene.sensor_model.empty()
             ? "line-laser " + std::to_string(scene.sensor.points_per_profile)
             : scene.sensor_model;
}

/// Checks a process path's top-level keys before it is copied as it is (comments and all).
void checkProcessPath(const fs::path& path) {
  const YamlNode root = YamlNode::loadFile(path);
  root.expectOnlyKeys({"frame", "units", "waypoints"});
  if (!root["waypoints"].isSequence()) root["waypoints"].fail("expected a list of waypoints");
}

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read the file", Location{path.string(), std::nullopt, {}});
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string datasetYaml(const SceneConfig& scene, const SimulatedDataset& data) {
  std::ostringstream y;
  y << "# Written by the cellmap scan simulator from " << scene.file.filename().string()
    << " (seed " << scene.seed << "). Format: datasets/README.md.\n";
  y << "format: cellmap-dataset/1\n";
  y << "name: " << scene.name << "\n";
  y << "sensor:\n";
  y << "  vendor: " << quoted(scene.sensor_vendor) << "\n";
  y << "  model: " << quoted(sensorModel(scene)) << "\n";
  y << "  points_per_profile: " << scene.sensor.points_per_profile << "\n";
  y << "  units: m\n";
  y << "calibration:\n";
  y << "  poses: flange\n";
  y << "  T_flange_sensor: " << poseText(scene.robot.T_flange_sensor) << "\n";
  y << "  time_offset: " << fmt(scene.robot.time_offset, 6) << "\n";
  y << "passes:\n";
  for (const auto& p : data.passes) {
    y << "  - name: " << p.name << "\n";
    y << "    profiles: " << p.name << "/profiles.pcd\n";
    y << "    stamps: " << p.name << "/stamps.csv\n";
    y << "    poses: " << p.name << "/poses.tum\n";
  }
  if (scene.part) {
    y << "part:\n";
    y << "  mesh: part/part.stl\n";
    y << "  units: m\n";
    y << "  nominal_pose: part/nominal_pose.yaml\n";
    if (!scene.part->process_path.empty()) y << "process_path: process_path.yaml\n";
  }
  y << "ground_truth: ground_truth.yaml\n";
  return y.str();
}

/// How to make the folder again, with the scene named relative to the dataset folder when it
/// lies inside it (the shipped datasets keep their scene in scene/).
std::string regenerateCommand(const SceneConfig& scene, const fs::path& out_dir) {
  std::error_code ec;
  const fs::path rel = fs::relative(fs::absolute(scene.file), fs::absolute(out_dir), ec);
  const bool inside = !ec && !rel.empty() && *rel.begin() != "..";
  return "cellmap simulate " +
         (inside ? "<this folder>/" + rel.generic_string() : scene.file.filename().string()) +
         " -o <this folder>";
}

std::string readme(const SceneConfig& scene, const SimulatedDataset& data,
                   const fs::path& out_dir) {
  const auto& s = scene.sensor;
  const auto& r = scene.robot;
  std::ostringstream md;
  md << "# " << scene.name << "\n\n";
  md << "A synthetic line-laser recording made by the cellmap scan simulator "
        "(`tools/simulator/`). Deterministic: the same scene and seed give the same files.\n\n";
  if (!scene.description.empty())
    md << scene.description << (scene.description.back() == '\n' ? "" : "\n") << "\n";
  md << "Regenerate with (paths relative to this dataset folder)\n\n```\n"
     << regenerateCommand(scene, out_dir) << "\n```\n\n";
  md << "## Scene\n\n";
  md << "Scene file `" << scene.file.filename().string() << "`, seed **" << scene.seed << "**.\n\n";
  md << "| mesh | file | position (m) | rotation | part |\n| --- | --- | --- | --- | --- |\n";
  for (const auto& m : scene.meshes) {
    const Eigen::Vector3d t = m.T_world_mesh.translation();
    md << "| " << m.name << " | " << m.file.filename().string() << " | " << fmt(t.x(), 4) << ", "
       << fmt(t.y(), 4) << ", " << fmt(t.z(), 4) << " | "
       << deg(rotationAngle(m.T_world_mesh, Pose::Identity())) << " | "
       << (scene.part && scene.part->mesh == m.name ? "yes" : "") << " |\n";
  }
  if (scene.part) {
    md << "\nThe part's true pose is in `ground_truth.yaml`; `part/nominal_pose.yaml` is the "
          "starting guess (it differs from the truth by "
       << mm(translationDistance(data.T_world_part, data.T_world_part_nominal)) << " and "
       << deg(rotationAngle(data.T_world_part, data.T_world_part_nominal)) << ").\n";
  }
  md << "\n## Sensor\n\n";
  md << "Line-laser triangulation: the emitter is the sensor origin, the laser plane is the "
        "sensor's x–z plane, the camera sits at a baseline along +y and looks at the plane. A "
        "point "
        "is recorded only if the laser reaches it first and the camera sees it unobstructed.\n\n";
  md << "| parameter | value |\n| --- | --- |\n";
  md << "| points per profile | " << s.points_per_profile << " |\n";
  md << "| field width at standoff | " << mm(s.field_width) << " |\n";
  md << "| standoff | " << mm(s.standoff) << " |\n";
  md << "| measuring range (z) | " << mm(s.nearZ()) << " … " << mm(s.farZ()) << " |\n";
  md << "| triangulation angle | " << deg(s.triangulation_angle) << " |\n";
  md << "| baseline (+y) | " << mm(s.effectiveBaseline()) << " |\n";
  md << "| profile rate | " << fmt(s.profile_rate_hz, 1) << " Hz |\n";
  md << "| range noise (1 σ) | " << mm(s.range_noise) << " |\n";
  md << "| grazing dropouts | from " << deg(s.dropout_start_angle) << " to all at "
     << deg(s.dropout_full_angle) << " incidence |\n";
  md << "| outlier rate (multiple reflections) | " << s.outlier_rate << " per ray |\n";
  md << "\n## Robot and clocks\n\n";
  md << "`poses.tum` is the flange pose the robot reported, on the robot clock at "
     << fmt(r.pose_rate_hz, 1) << " Hz; robot time = sensor time + " << fmt(r.time_offset, 6)
     << " s (`calibration.time_offset`). The sensor clock starts at "
     << fmt(r.sensor_clock_start, 3)
     << " s. Per-pass robot pose error: " << mm(r.pose_error_translation) << ", "
     << deg(r.pose_error_rotation)
     << " (flange frame; the truth is in `ground_truth/`). "
        "Hand-eye `T_flange_sensor` (m, qx qy qz qw): `"
     << poseText(r.T_flange_sensor) << "`.\n\n";
  md << "| pass | sweep | speed | view (sensor z at start) | profiles | valid points | dropouts | "
        "outliers | sensor time (s) | pose samples |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  std::size_t total_profiles = 0, total_valid = 0, total_dropouts = 0, total_outliers = 0;
  for (std::size_t i = 0; i < data.passes.size(); ++i) {
    const auto& p = data.passes[i];
    std::size_t valid = 0, dropouts = 0, outliers = 0;
    for (const auto& pr : p.profiles) {
      valid += pr.valid;
      dropouts += pr.dropouts;
      outliers += pr.outliers;
    }
    std::string sweep = "—", speed = "—", view = "—";
    if (i < scene.passes.size()) {
      const SweepConfig& c = scene.passes[i];
      const Eigen::Vector3d a = c.T_world_sensor_start.translation();
      if (c.kind == SweepConfig::Kind::Line) {
        sweep = "line " + fmt(a.x(), 3) + ", " + fmt(a.y(), 3) + ", " + fmt(a.z(), 3) + " → " +
                fmt(c.end.x(), 3) + ", " + fmt(c.end.y(), 3) + ", " + fmt(c.end.z(), 3) + " m";
      } else {
        const Eigen::Vector3d r = a - c.center;
        sweep = "arc " + fmt(c.angle * kRadToDeg, 1) + " deg, radius " +
                fmt((r - c.axis * c.axis.dot(r)).norm(), 3) + " m about " + fmt(c.center.x(), 3) +
                ", " + fmt(c.center.y(), 3) + ", " + fmt(c.center.z(), 3);
      }
      speed = fmt(c.speed * 1e3, 0) + " mm/s";
      const Eigen::Vector3d z = c.T_world_sensor_start.linear().col(2);
      view = fmt(z.x(), 3) + ", " + fmt(z.y(), 3) + ", " + fmt(z.z(), 3);
    }
    md << "| " << p.name << " | " << sweep << " | " << speed << " | " << view << " | "
       << p.profiles.size() << " | " << valid << " | " << dropouts << " | " << outliers << " | "
       << fmt(p.stamps.front(), 3) << " … " << fmt(p.stamps.back(), 3) << " | "
       << p.robot_log.size() << " |\n";
    total_profiles += p.profiles.size();
    total_valid += valid;
    total_dropouts += dropouts;
    total_outliers += outliers;
  }
  md << "| **all** | | | | " << total_profiles << " | " << total_valid << " | " << total_dropouts
     << " | " << total_outliers << " | | |\n";
  md << "\n## Units, licence, known artefacts\n\n";
  md << "Metres, seconds, radians; PCD coordinates in m in the sensor frame, NaN = no return. "
        "Synthetic data, free to use under the licence of the cellmap project. Artefacts by "
        "design: laser and camera occlusion shadows beside steps, dropouts at grazing incidence, "
        "a small rate of outliers anywhere in the measuring range, Gaussian range noise along "
        "the laser ray (y is exactly 0).\n";
  return md.str();
}

}  // namespace

void writeProfilesPcd(const fs::path& path, const std::vector<Profile>& profiles,
                      std::size_t points_per_profile) {
  if (profiles.empty())
    throw Error("a pass recorded no profile: its sweep is shorter than one profile period",
                Location{path.string(), std::nullopt, {}});
  pcl::PointCloud<pcl::PointXYZ> cloud(static_cast<std::uint32_t>(points_per_profile),
                                       static_cast<std::uint32_t>(profiles.size()));
  cloud.is_dense = false;
  for (std::size_t r = 0; r < profiles.size(); ++r) {
    if (profiles[r].points.size() != points_per_profile)
      throw Error("profile " + std::to_string(r) + " has " +
                  std::to_string(profiles[r].points.size()) + " points, expected " +
                  std::to_string(points_per_profile));
    for (std::size_t c = 0; c < points_per_profile; ++c) {
      const Eigen::Vector3f& p = profiles[r].points[c];
      auto& q = cloud[r * points_per_profile + c];  // at(c, r) refuses a single-row cloud
      q.x = p.x();
      q.y = p.y();
      q.z = p.z();
    }
  }
  writeAtomically(path, [&](const fs::path& tmp) {
    const SilenceStderr quiet;  // PCL prints its own line for a full disk
    return pcl::io::savePCDFileBinaryCompressed(tmp.string(), cloud) == 0;
  });
}

void writeStampsCsv(const fs::path& path, const std::vector<double>& stamps) {
  std::string out = "index,time,encoder\n";
  for (std::size_t i = 0; i < stamps.size(); ++i)
    out += std::to_string(i) + "," + fmt(stamps[i], 6) + ",0\n";
  writeTextAtomically(path, out);
}

void writeTum(const fs::path& path, const std::vector<StampedPose>& poses,
              const std::string& comment) {
  writeTextAtomically(path, tumText(poses, comment));
}

namespace {

/// Every file of the dataset, into `dir` (the staging folder of `out_dir`).
void writeFiles(const SceneConfig& scene, const SimulatedDataset& data, const fs::path& out_dir,
                const fs::path& dir) {
  for (const auto& p : data.passes) {
    writeProfilesPcd(dir / p.name / "profiles.pcd", p.profiles, scene.sensor.points_per_profile);
    writeStampsCsv(dir / p.name / "stamps.csv", p.stamps);
    writeTum(dir / p.name / "poses.tum", p.robot_log,
             "T_world_flange as reported by the robot, robot clock (sensor time + time_offset)");
    writeTum(dir / "ground_truth" / (p.name + ".tum"), p.true_sensor_poses,
             "true T_world_sensor at every profile stamp, sensor clock");
  }
  if (scene.part) {
    writeStl(dir / "part" / "part.stl", data.part_mesh);
    writeTextAtomically(
        dir / "part" / "nominal_pose.yaml",
        "# T_world_part as the cell layout says: the starting guess for localization\n"
        "T_world_part: " +
            poseText(data.T_world_part_nominal) + "\n");
    if (!scene.part->process_path.empty())
      writeTextAtomically(dir / "process_path.yaml", readText(scene.part->process_path));
  }
  std::string gt = "# The truth behind this simulated recording.\n";
  if (scene.part) gt += "T_world_part: " + poseText(data.T_world_part) + "\n";
  gt += "sensor_poses:\n";
  for (const auto& p : data.passes) gt += "  " + p.name + ": ground_truth/" + p.name + ".tum\n";
  writeTextAtomically(dir / "ground_truth.yaml", gt);
  writeTextAtomically(dir / "README.md", readme(scene, data, out_dir));
  writeTextAtomically(dir / "dataset.yaml", datasetYaml(scene, data));
}

}  // namespace

void writeDataset(const SceneConfig& scene, const SimulatedDataset& data, const fs::path& out_dir) {
  if (scene.part && !scene.part->process_path.empty()) checkProcessPath(scene.part->process_path);
  // The whole dataset appears at once, written holding the folder's lock
  // (pipeline/output_folder.hpp); files of an existing folder that the simulation does not write
  // (the scene beside it, say) stay.
  OutputFolder folder(out_dir, OutputFolderOptions{OldFiles::Keep, {}, false});
  const fs::path& dir = folder.staging();
  try {
    writeFiles(scene, data, out_dir, dir);
    (void)folder.commit();
  } catch (const OutputError& e) {
    throw OutputError(folder.inOutputTerms(e.message()), e.where());
  }
}

}  // namespace cellmap::sim
