#include "tools/cellmap/check_command.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "pipeline/core/units.hpp"
#include "pipeline/process_path_io.hpp"
#include "pipeline/progress.hpp"
#include "stages/check/stage/check_stages.hpp"
#include "stages/mapping/octree_io.hpp"
#include "stages/robot/robot_yaml.hpp"
#include "tools/cellmap/cli_progress.hpp"
#include "tools/cellmap/cli_units.hpp"

namespace cellmap::cli {

namespace fs = std::filesystem;

struct CheckCommand::Args {
  std::string map, robot, joints, states, path, step = "1 mm", home, heading = "0", tilt = "0",
                                                max_jump = "30", tool_orientation;
  std::size_t max_poses = check::PathCheckOptions::kDefaultMaxPoses;
  bool json = false, fcl = false;
};

namespace {

double angleOption(const std::string& text, const char* option) {
  const auto v = parseQuantity(text, Quantity::Angle, "deg");
  if (!v)
    throw ConfigError("expected an angle (degrees, or with a unit), got '" + text + "'",
                      Location{std::string("--") + option, std::nullopt, {}});
  return *v;
}

void printState(const std::string& label, const check::StateCheck& s) {
  std::printf("%s: %s", label.c_str(), s.free() ? "free" : "NOT FREE");
  if (!s.within_limits) std::printf(", outside the joint limits");
  if (s.collides)
    std::printf(", %s collides with the voxel at [%.4f, %.4f, %.4f] m (%.1f mm)", s.link.c_str(),
                s.voxel.center.x(), s.voxel.center.y(), s.voxel.center.z(), s.voxel.size_m * 1e3);
  if (s.self_collision)
    std::printf(", self-collision %s - %s", s.self_collision->first.c_str(),
                s.self_collision->second.c_str());
  if (s.clearance_m)
    std::printf("; clearance %.1f mm (%s)", *s.clearance_m * 1e3, s.clearance_link.c_str());
  else
    std::printf("; clearance beyond the limit (%zu shapes)", s.clearance_shapes);
  if (s.fcl_collides) std::printf("; FCL: %s", *s.fcl_collides ? "collides" : "free");
  std::printf("\n");
}

void printPoses(const char* what, const std::vector<check::PosePoint>& poses) {
  for (const auto& p : poses) {
    const Eigen::Vector3d x = p.T_world_tcp.translation();
    std::printf("  %s pose %zu (segment %zu) at [%.4f, %.4f, %.4f] m", what, p.index, p.segment,
                x.x(), x.y(), x.z());
    if (p.reachable && p.state.collides)
      std::printf(": %s hits the voxel at [%.4f, %.4f, %.4f] m (%.1f mm)", p.state.link.c_str(),
                  p.state.voxel.center.x(), p.state.voxel.center.y(), p.state.voxel.center.z(),
                  p.state.voxel.size_m * 1e3);
    else if (p.reachable && p.state.self_collision)
      std::printf(": %s - %s", p.state.self_collision->first.c_str(),
                  p.state.self_collision->second.c_str());
    else if (p.jump)
      std::printf(": a joint moves %.1f deg", p.joint_jump_rad * 180.0 / M_PI);
    std::printf("\n");
  }
}

}  // namespace

robot::JointVector joints(const std::string& text, const robot::RobotModel& robot,
                          const Location& where) {
  return check::parseJointText(text, robot.dof(), robot.name(), where);
}

CheckCommand::CheckCommand(CLI::App& app) : args_(std::make_unique<Args>()) {
  Args& a = *args_;
  sub_ = app.add_subcommand(
      "check",
      "robot states or a process path (with IK) against a map: collisions (which link, which "
      "voxel), self-collision, clearance, reachability. Exit 0: all free (and reachable); 1: "
      "something collides, is unreachable or flips configuration; 2: bad input");
  sub_->add_option("MAP", a.map, "the map (.bt or .ot: an OctoMap or a Multimap)")->required();
  sub_->add_option("--robot", a.robot, "the ROBOT.yaml (datasets/robots/README.md)")->required();
  auto* j = sub_->add_option("--joints", a.joints,
                             "one state: the joint values, comma-separated, in DEGREES (or each "
                             "with a unit: 1.2 rad)");
  auto* s = sub_->add_option(
      "--states", a.states,
      "a file of states: one joint vector per line (degrees, comma- or space-separated; # "
      "comments)");
  auto* p = sub_->add_option("--path", a.path, "a process path (YAML, frame: world)");
  j->excludes(s)->excludes(p);
  s->excludes(p);
  sub_->add_option("--step", a.step, "with --path: distance between checked tool poses")
      ->capture_default_str();
  sub_->add_option("--home", a.home,
                   "with --path: the joint vector (degrees) the first IK solution is chosen "
                   "nearest to (default: the ROBOT.yaml's home, else all zeros)");
  sub_->add_option("--heading", a.heading,
                   "with --path, where a waypoint gives no orientation: the torch points down "
                   "(TCP z along world -z), turned by this about world z (degrees)")
      ->capture_default_str();
  sub_->add_option("--tilt", a.tilt, "... and tilted by this about the TCP's x axis (degrees)")
      ->capture_default_str();
  sub_->add_option("--tool-orientation", a.tool_orientation,
                   "with --path, instead of --heading and --tilt: the TCP's world orientation "
                   "where a waypoint gives none, qx,qy,qz,qw or roll,pitch,yaw about world x, y, "
                   "z (degrees); the torch down is 180,0,0");
  sub_->add_option("--max-jump", a.max_jump,
                   "with --path: a larger joint change between neighbouring poses is a "
                   "configuration flip (degrees)")
      ->capture_default_str();
  sub_->add_option("--max-poses", a.max_poses,
                   "with --path: the most tool poses the path may make at --step; with --states: "
                   "the most states the file may hold (refused before the map is read)")
      ->capture_default_str();
  sub_->add_flag("--fcl", a.fcl, "also ask FCL (the reference engine) and show its verdict");
  sub_->add_flag("--json", a.json, "the result as JSON");
}

CheckCommand::~CheckCommand() = default;

bool CheckCommand::chosen() const { return sub_->parsed(); }

int CheckCommand::run() const {
  const Args& a = *args_;
  try {
    const int given = !a.joints.empty() + !a.states.empty() + !a.path.empty();
    if (given != 1)
      throw ConfigError("give exactly one of --joints, --states, --path",
                        Location{"check", std::nullopt, {}});
    // Options of --path are refused with --joints and --states, not silently ignored.
    if (a.path.empty())
      for (const char* option :
           {"--step", "--home", "--heading", "--tilt", "--tool-orientation", "--max-jump"})
        if (sub_->count(option) > 0)
          throw ConfigError("is an option of --path; --joints and --states do not use it",
                            Location{option, std::nullopt, {}});
    if (a.max_poses < 1)
      throw ConfigError("must be at least 1", Location{"--max-poses", std::nullopt, {}});
    // Every input but the map is read and checked first: loading a map takes seconds, and bad
    // input must fail at once.
    const robot::RobotModel robot = robot::loadRobot(a.robot);
    check::PathCheckOptions po;
    std::optional<ProcessPath> path;
    std::vector<std::pair<std::string, robot::JointVector>> states;
    if (!a.path.empty()) {
      const double step = length({a.step}, "--step", "--step 1 mm");
      if (!(step > 0.0))
        throw ConfigError("expected a length > 0 (1 mm), got '" + a.step + "'",
                          Location{"--step", std::nullopt, {}});
      po.step_m = step;
      po.max_poses = a.max_poses;
      po.step_key = "--step";
      po.max_poses_key = "--max-poses";
      po.heading_rad = angleOption(a.heading, "heading");
      po.tilt_rad = angleOption(a.tilt, "tilt");
      po.max_joint_jump_rad = angleOption(a.max_jump, "max-jump");
      if (!(po.max_joint_jump_rad > 0.0))
        throw ConfigError("must be > 0, got '" + a.max_jump + "'",
                          Location{"--max-jump", std::nullopt, {}});
      if (!a.home.empty()) po.home = joints(a.home, robot, Location{"--home", std::nullopt, {}});
      if (!a.tool_orientation.empty()) {
        const Location where{"--tool-orientation", std::nullopt, {}};
        if (po.heading_rad != 0.0 || po.tilt_rad != 0.0)
          throw ConfigError("replaces --heading and --tilt: give either", where);
        po.tool_orientation =
            check::parseToolOrientation(check::splitJointValues(a.tool_orientation), where);
      }
      path = readProcessPath(a.path);
      if (path->frame != ProcessPath::Frame::World)
        throw InputError(
            "the path is in the part frame; the map is in the world: give a "
            "frame: world path (or localize the part first)",
            Location{a.path, std::nullopt, "frame"});
      // The pose count, refused here rather than after the map is loaded.
      try {
        if (check::countPathPoses(*path, po.step_m) > static_cast<double>(po.max_poses))
          (void)check::samplePath(*path, po);  // refuses, naming --step and --max-poses
      } catch (const ConfigError& e) {
        throw ConfigError(e.message(), Location{a.path, std::nullopt, e.where().key});
      }
    } else if (!a.joints.empty()) {
      states.emplace_back("state", joints(a.joints, robot, Location{"--joints", std::nullopt, {}}));
    } else {
      states = check::readStatesFile(a.states, robot.dof(), robot.name(), a.max_poses);
    }

    const auto tree = readMapShowingProgress(a.map, "check: reading the map");
    check::StateCheckOptions options;
    options.fcl_cross_check = a.fcl;
    const check::StateChecker checker(robot, *tree, options);

    if (path) {
      ProgressLine line("check --path", spdlog::should_log(spdlog::level::info));
      line.start();
      const check::PathCheck result = check::checkPath(checker, *path, po, line.callback());
      line.finish();
      if (a.json) {
        nlohmann::json out = toJson(result);
        out["map"] = a.map;
        out["robot"] = a.robot;
        out["path"] = a.path;
        out["step_m"] = po.step_m;
        std::cout << out.dump(2) << "\n";
      } else {
        std::printf(
            "%s: %zu tool poses every %.2f mm: %zu unreachable, %zu colliding, %zu "
            "self-colliding, %zu joint jumps (max %.1f deg); ",
            a.path.c_str(), result.poses, po.step_m * 1e3, result.unreachable, result.colliding,
            result.self_colliding, result.jumps, result.max_joint_jump_rad * 180.0 / M_PI);
        if (result.min_clearance_m)
          std::printf("min clearance %.1f mm; %.2f s\n", *result.min_clearance_m * 1e3,
                      result.seconds);
        else
          std::printf("min clearance beyond %.0f mm; %.2f s\n", options.max_clearance_m * 1e3,
                      result.seconds);
        printPoses("unreachable", result.unreachable_examples);
        printPoses("colliding", result.colliding_examples);
        printPoses("self-colliding", result.self_colliding_examples);
        printPoses("jump at", result.jump_examples);
      }
      return result.ok() ? 0 : 1;
    }

    bool all_free = true;
    nlohmann::json out = nlohmann::json::array();
    std::vector<check::StateCheck> results;
    {
      ProgressLine line("check --states", spdlog::should_log(spdlog::level::info));
      line.start();
      const ProgressCallback progress = line.callback();
      ProgressTicker ticker(progress, states.size(), "states", 8);
      for (const auto& state : states) {
        results.push_back(checker.check(state.second));
        ticker.tick();
      }
    }
    for (std::size_t i = 0; i < states.size(); ++i) {
      const auto& [label, q] = states[i];
      const check::StateCheck& r = results[i];
      all_free = all_free && r.free();
      if (a.json) {
        nlohmann::json j = toJson(r);
        j["state"] = label;
        for (Eigen::Index i = 0; i < q.size(); ++i) j["joints_deg"].push_back(q[i] * 180.0 / M_PI);
        out.push_back(j);
      } else {
        printState(label, r);
      }
    }
    if (a.json) std::cout << out.dump(2) << "\n";
    return all_free ? 0 : 1;
  } catch (const Error& e) {
    // README "Exit codes": 2 for bad input, 3 for an output that cannot be written, ...
    spdlog::error("{}", e.what());
    return exitCode(e);
  } catch (const fs::filesystem_error& e) {
    spdlog::error("{}", e.what());
    return static_cast<int>(Exit::BadInput);
  }
}

}  // namespace cellmap::cli
