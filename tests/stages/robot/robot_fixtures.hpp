#pragma once
/// The robots the tests run on: the shipped cellmap_arm, and the ROS-Industrial KUKA KR 16-2 and
/// ABB IRB 2400 of ../shared/data/robots (a ROBOT.yaml written for them from their DERIVED
/// kinematics files), plus random joint vectors within the limits.
#include <array>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "stages/robot/robot_model.hpp"

namespace cellmap::test {

/// datasets/robots/cellmap_arm/robot.yaml.
[[nodiscard]] std::filesystem::path cellmapArmYaml();

/// A ROBOT.yaml in `folder` for a robot of ../shared/data/robots/<robot> (kuka_kr16_2,
/// abb_irb2400): its collision URDF, the OPW block of its DERIVED yaml, the base at the origin.
/// `extra` is appended (more top-level keys). Empty if the data is absent.
[[nodiscard]] std::filesystem::path sharedRobotYaml(const std::string& robot,
                                                    const std::filesystem::path& folder,
                                                    const std::string& extra = {});

/// Writes a binary STL of the triangles (indices into vertices) and returns its path.
std::filesystem::path writeStl(const std::filesystem::path& path,
                               const std::vector<Eigen::Vector3d>& vertices,
                               const std::vector<std::array<int, 3>>& triangles);

/// The unit cube [0, 1]^3 as 8 vertices and 12 outward triangles.
[[nodiscard]] collision::ConvexHull unitCube();

/// A joint vector uniform within the robot's limits.
[[nodiscard]] robot::JointVector randomJoints(const robot::RobotModel& model, std::mt19937& rng);

}  // namespace cellmap::test
