#pragma once
/// `cellmap render MAP ... --robot ROBOT.yaml (--joints q1,...,qn | --path PATH.yaml
/// [--robot-poses N])`: the robot's collision shapes (links and tool) drawn among the map's
/// voxels, at one joint vector or at a few poses along the path (IK as `cellmap check --path`
/// chooses it: each solution nearest the previous, the first nearest the robot's home).
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "pipeline/core/process_path.hpp"
#include "tools/render/render.hpp"

namespace cellmap::cli {

struct RenderRobotArgs {
  std::string robot;   ///< the ROBOT.yaml; empty: no robot
  std::string joints;  ///< degrees (or each with a unit), comma- or space-separated
  int poses = 5;       ///< with a path: robot poses drawn along it, both ends included (<= 1000)
};

/// Adds --robot, --joints and --robot-poses to the render subcommand.
void addRenderRobotOptions(CLI::App& render, RenderRobotArgs& args);

/// The robot's shapes to draw (empty without --robot). Logs each pose drawn, and each path pose
/// out of reach (not drawn). Throws ConfigError naming the option for bad input (a robot
/// without --joints or a path, --joints without a robot, a wrong joint count, a value that is not
/// an angle), and what loadRobot() throws for a bad ROBOT.yaml.
[[nodiscard]] std::vector<render::Solid> robotSolids(const RenderRobotArgs& args,
                                                     const ProcessPath* path);

}  // namespace cellmap::cli
