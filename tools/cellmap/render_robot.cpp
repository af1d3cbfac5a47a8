#include "tools/cellmap/render_robot.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>

#include "pipeline/core/error.hpp"
#include "stages/check/path_check.hpp"
#include "stages/robot/robot_yaml.hpp"
#include "tools/cellmap/check_command.hpp"

namespace cellmap::cli {

namespace {

// The links in a light steel grey, the tool darker, so that the torch stands out at the part.
constexpr std::array<std::uint8_t, 3> kLinkRgb{176, 182, 194};
constexpr std::array<std::uint8_t, 3> kToolRgb{82, 86, 98};
/// The most tool poses IK is solved at along a path (their spacing grows on a longer path).
constexpr std::size_t kMaxToolPoses = 100'000;
/// The most robot poses drawn along a path (each adds every link's shapes to the picture).
constexpr int kMaxRobotPoses = 1000;

void addPose(std::vector<render::Solid>& out, const robot::RobotModel& robot,
             const robot::JointVector& q) {
  for (const robot::WorldShape& s : robot.worldShapes(q))
    out.push_back({s.shape, s.link == robot::kToolLink ? kToolRgb : kLinkRgb});
}

std::string degrees(const robot::JointVector& q) {
  std::string out;
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.1f", i ? ", " : "", q[i] * 180.0 / M_PI);
    out += buf;
  }
  return out;
}

}  // namespace

void addRenderRobotOptions(CLI::App& render, RenderRobotArgs& args) {
  render.add_option("--robot", args.robot,
                    "a ROBOT.yaml (datasets/robots/README.md): its link and tool shapes drawn "
                    "among the voxels, at --joints or along --path");
  render.add_option("--joints", args.joints,
                    "with --robot: the joint values, comma-separated, in DEGREES (or each with a "
                    "unit: 1.2 rad)");
  render
      .add_option(
          "--robot-poses", args.poses,
          "with --robot and --path: robot poses drawn along the path, evenly spaced, "
          "both ends included (IK nearest the previous pose, as `cellmap check`; at most 1000)")
      ->capture_default_str();
}

std::vector<render::Solid> robotSolids(const RenderRobotArgs& args, const ProcessPath* path) {
  if (args.robot.empty()) {
    if (!args.joints.empty())
      throw ConfigError("--joints needs --robot: whose joints?",
                        Location{"--joints", std::nullopt, {}});
    return {};
  }
  if (args.joints.empty() && !path)
    throw ConfigError("--robot needs --joints (one state) or --path (poses along it)",
                      Location{"--robot", std::nullopt, {}});
  if (!args.joints.empty() && path)
    throw ConfigError(
        "give --joints (the robot at one state) or --path (the robot along it), not both",
        Location{"--joints", std::nullopt, {}});
  if (args.poses < 1 || args.poses > kMaxRobotPoses)
    throw ConfigError(
        "must be in 1 … " + std::to_string(kMaxRobotPoses) + ", got " + std::to_string(args.poses),
        Location{"--robot-poses", std::nullopt, {}});
  const robot::RobotModel robot = robot::loadRobot(args.robot);
  std::vector<render::Solid> out;
  if (!args.joints.empty()) {
    const robot::JointVector q = joints(args.joints, robot, Location{"--joints", std::nullopt, {}});
    if (!robot.withinLimits(q))
      spdlog::warn("{} at ({}) deg is outside its joint limits; drawn anyway", robot.name(),
                   degrees(q));
    addPose(out, robot, q);
    return out;
  }

  // Along the path: the tool poses and IK of `cellmap check --path` (1 mm apart, torch down, or
  // farther apart on a path so long that it would make more than kMaxToolPoses), and of them
  // `poses` evenly spaced.
  check::PathCheckOptions sampling;
  const std::size_t segments = path->waypoints.size() - 1;
  if (segments + 1 >= kMaxToolPoses)
    throw ConfigError("the path has " + std::to_string(segments + 1) +
                          " waypoints; the robot is drawn along a path of fewer than " +
                          std::to_string(kMaxToolPoses),
                      Location{"--robot-poses", std::nullopt, {}});
  if (check::countPathPoses(*path, sampling.step_m) > static_cast<double>(kMaxToolPoses)) {
    double length = 0.0;
    for (std::size_t s = 0; s < segments; ++s)
      length += (path->waypoints[s + 1].position - path->waypoints[s].position).norm();
    sampling.step_m = length / static_cast<double>(kMaxToolPoses - segments - 1);
    spdlog::info("the path is {:.4g} m long: IK along it every {:.4g} mm", length,
                 sampling.step_m * 1e3);
  }
  sampling.max_poses = kMaxToolPoses + segments + 1;  // rounding up per segment
  const auto tool_poses = check::samplePath(*path, sampling);
  const auto solved = check::solveAlong(robot, tool_poses, robot.homeOrZero());
  const std::size_t n = tool_poses.size();
  const std::size_t wanted = std::min(n, static_cast<std::size_t>(args.poses));
  std::size_t drawn = 0, unreachable = 0;
  for (std::size_t k = 0; k < wanted; ++k) {
    const std::size_t i =
        wanted == 1 ? 0 : static_cast<std::size_t>(std::lround(double(k) * (n - 1) / (wanted - 1)));
    const Eigen::Vector3d p = tool_poses[i].second.translation();
    if (!solved[i]) {
      ++unreachable;
      spdlog::warn(
          "robot pose {} of {} (tool pose {} of {}, at [{:.4f}, {:.4f}, {:.4f}] m): out "
          "of {}'s reach, not drawn",
          k + 1, wanted, i, n, p.x(), p.y(), p.z(), robot.name());
      continue;
    }
    spdlog::info(
        "robot pose {} of {} (tool pose {} of {}, at [{:.4f}, {:.4f}, {:.4f}] m): joints "
        "({}) deg",
        k + 1, wanted, i, n, p.x(), p.y(), p.z(), degrees(*solved[i]));
    addPose(out, robot, *solved[i]);
    ++drawn;
  }
  spdlog::info("{} drawn at {} of {} poses along the path ({} out of reach)", robot.name(), drawn,
               wanted, unreachable);
  return out;
}

}  // namespace cellmap::cli
