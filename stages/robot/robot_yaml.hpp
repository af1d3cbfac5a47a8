#pragma once
/// ROBOT.yaml: the user's description of the robot in the cell (its keys:
/// datasets/robots/README.md).
#include <filesystem>

#include "stages/robot/robot_model.hpp"

namespace cellmap::robot {

/// Reads a ROBOT.yaml and the URDF and meshes it names. A wrong key, type or value in the YAML
/// (and OPW parameters that disagree with the URDF chain) throw ConfigError naming
/// file:line:key; a broken URDF or mesh throws InputError naming the URDF and the mesh.
[[nodiscard]] RobotModel loadRobot(const std::filesystem::path& robot_yaml);

}  // namespace cellmap::robot
