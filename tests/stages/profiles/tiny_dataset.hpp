#pragma once
/// Writes tiny datasets for the loader tests: a few profiles of known points (PCL's writer),
/// stamps.csv, poses.tum from an analytic trajectory, and dataset.yaml.
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "pipeline/core/geometry.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::test {

/// A robot flange moving at constant velocity while turning at a constant rate about a fixed
/// axis: linear interpolation and slerp between samples reproduce it exactly.
struct AnalyticTrajectory {
  Eigen::Vector3d p0{0.5, -0.2, 0.8};
  Eigen::Vector3d velocity{0.1, 0.05, -0.02};  ///< m/s
  Eigen::Vector3d axis = Eigen::Vector3d(0.2, 0.3, 1.0).normalized();
  double rate = 0.4;  ///< rad/s
  Eigen::Quaterniond q0 = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));

  [[nodiscard]] Pose at(double t) const {
    Pose T = Pose::Identity();
    T.linear() = (Eigen::AngleAxisd(rate * t, axis) * q0).toRotationMatrix();
    T.translation() = p0 + velocity * t;
    return T;
  }
};

/// One pass of a tiny dataset.
struct TinyPass {
  std::string name = "pass_0";
  int width = 4;
  int height = 5;
  double first_stamp = 0.05;  ///< sensor time of profile 0, s
  double stamp_step = 0.1;    ///< s between profiles
  double log_start = 0.0;     ///< first pose sample, robot clock
  double log_end = 1.0;       ///< last pose sample
  double log_step = 0.1;      ///< s between pose samples
  bool intensity = true;
  bool compressed = true;
  /// Sensor-frame point (in the dataset's units) of profile r, column c; NaN = no return.
  std::function<Eigen::Vector4f(int r, int c)> point = [](int r, int c) {
    return Eigen::Vector4f(0.01f * static_cast<float>(c) - 0.015f, 0.0f,
                           0.2f + 0.001f * static_cast<float>(r), static_cast<float>(10 * r + c));
  };
};

/// A whole tiny dataset; write() puts it on disk and returns dataset.yaml.
struct TinyDataset {
  std::vector<TinyPass> passes{TinyPass{}};
  AnalyticTrajectory trajectory;
  std::string poses = "flange";
  Pose T_flange_sensor = makePose({0.01, 0.02, 0.1}, {0.0, 0.0, std::sin(0.25), std::cos(0.25)});
  double time_offset = 0.0;
  std::string units = "m";
  std::string extra_yaml;   ///< appended to dataset.yaml verbatim
  std::string sensor_yaml;  ///< added to dataset.yaml's sensor map (lines indented by 2)

  /// The true T_world_sensor of a profile recorded at sensor time t.
  [[nodiscard]] Pose sensorPose(double t) const {
    const Pose T = trajectory.at(t + time_offset);
    return poses == "flange" ? Pose(T * T_flange_sensor) : T;
  }

  [[nodiscard]] std::string yaml() const {
    std::ostringstream y;
    y << std::setprecision(17);
    const Eigen::Vector3d p = T_flange_sensor.translation();
    const Eigen::Vector4d q = quaternionXYZW(T_flange_sensor);
    y << "format: cellmap-dataset/1\n"
      << "name: tiny\n"
      << "sensor:\n"
      << "  vendor: test\n"
      << "  model: tiny\n"
      << "  points_per_profile: " << passes.front().width << "\n"
      << "  units: " << units << "\n"
      << sensor_yaml << "calibration:\n"
      << "  poses: " << poses << "\n"
      << "  T_flange_sensor: {position: [" << p.x() << ", " << p.y() << ", " << p.z()
      << "], orientation: [" << q[0] << ", " << q[1] << ", " << q[2] << ", " << q[3] << "]}\n"
      << "  time_offset: " << time_offset << "\n"
      << "passes:\n";
    for (const auto& pass : passes)
      y << "  - name: " << pass.name << "\n"
        << "    profiles: " << pass.name << "/profiles.pcd\n"
        << "    stamps: " << pass.name << "/stamps.csv\n"
        << "    poses: " << pass.name << "/poses.tum\n";
    y << extra_yaml;
    return y.str();
  }

  std::filesystem::path write(const std::filesystem::path& folder) const {
    for (const auto& pass : passes) {
      const auto dir = folder / pass.name;
      std::filesystem::create_directories(dir);
      writePcd(pass, dir / "profiles.pcd");
      std::ostringstream s;
      s << std::setprecision(17) << "index,time,encoder\n";
      for (int r = 0; r < pass.height; ++r)
        s << r << "," << pass.first_stamp + r * pass.stamp_step << "," << 100 * r << "\n";
      writeFile(dir / "stamps.csv", s.str());
      std::ostringstream t;
      t << std::setprecision(17) << "# t x y z qx qy qz qw\n";
      const int n = static_cast<int>(std::lround((pass.log_end - pass.log_start) / pass.log_step));
      for (int i = 0; i <= n; ++i) {
        const double time = pass.log_start + i * pass.log_step;
        const Pose T = trajectory.at(time);
        const Eigen::Vector3d p = T.translation();
        const Eigen::Vector4d q =
            quaternionXYZW(T) * (i % 2 ? 2.0 : 1.0);  // unnormalized on purpose
        t << time << " " << p.x() << " " << p.y() << " " << p.z() << " " << q[0] << " " << q[1]
          << " " << q[2] << " " << q[3] << "\n";
      }
      writeFile(dir / "poses.tum", t.str());
    }
    return writeFile(folder / "dataset.yaml", yaml());
  }

  static void writePcd(const TinyPass& pass, const std::filesystem::path& file) {
    if (pass.intensity) {
      pcl::PointCloud<pcl::PointXYZI> cloud(pass.width, pass.height);
      for (int r = 0; r < pass.height; ++r)
        for (int c = 0; c < pass.width; ++c) {
          const Eigen::Vector4f v = pass.point(r, c);
          auto& q = cloud.at(c, r);
          q.x = v[0];
          q.y = v[1];
          q.z = v[2];
          q.intensity = v[3];
        }
      cloud.is_dense = false;
      if (pass.compressed)
        pcl::io::savePCDFileBinaryCompressed(file.string(), cloud);
      else
        pcl::io::savePCDFileBinary(file.string(), cloud);
    } else {
      pcl::PointCloud<pcl::PointXYZ> cloud(pass.width, pass.height);
      for (int r = 0; r < pass.height; ++r)
        for (int c = 0; c < pass.width; ++c) {
          const Eigen::Vector4f v = pass.point(r, c);
          cloud.at(c, r) = pcl::PointXYZ(v[0], v[1], v[2]);
        }
      cloud.is_dense = false;
      if (pass.compressed)
        pcl::io::savePCDFileBinaryCompressed(file.string(), cloud);
      else
        pcl::io::savePCDFileBinary(file.string(), cloud);
    }
  }
};

/// Runs f, expects an exception of type E whose what() contains every one of `parts`.
template <typename E, typename F>
::testing::AssertionResult throwsWith(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
  } catch (const E& e) {
    const std::string what = e.what();
    for (const auto& part : parts)
      if (what.find(part) == std::string::npos)
        return ::testing::AssertionFailure() << "message lacks '" << part << "': " << what;
    return ::testing::AssertionSuccess() << what;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw another type: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

}  // namespace cellmap::test
