#include "tools/cellmap/check_command.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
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
                                                max_jump = "30", tool_orientation, query = "all";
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
  if (s.query.clearance && s.clearance_m)
    std::printf("; clearance %.1f mm (%s)", *s.clearance_m * 1e3, s.clearance_link.c_str());
  else if (s.query.clearance)
    std::printf("; clearance beyond the limit (%zu shapes)", s.clearance_shapes);
  if (s.fcl_collides) std::printf("; FCL: %s", *s.fcl_collides ? "collides" : "free");
  if (!s.query.skippedText().empty())
    std::printf("; not computed: %s", s.query.skippedText().c_str());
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

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// On stderr (stdout holds the result): the map's read and the check's own time, per state after
/// loading, so a user (and tools/bench/check) sees what the check costs apart from the loading.
void logTiming(double read_s, std::size_t n, const char* what, double check_s) {
  spdlog::info("check: map read in {:.2f} s; {} {} checked in {:.3f} s ({:.4f} ms each)", read_s, n,
               what, check_s, n > 0 ? check_s * 1e3 / static_cast<double>(n) : 0.0);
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
  sub_->add_option("--robot", a.robot,
                   "the ROBOT.yaml (datasets/robots/README.md); without a tool in it the TCP is "
                   "the tip link (the flange)")
      ->required();
  auto* j = sub_->add_option("--joints", a.joints,
                             "one state: the joint values, comma-separated, in DEGREES (or each "
                             "with a unit: 1.2 rad); a negative first value needs the '=': "
                             "--joints=-41,30,-20,0,45,0");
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
  sub_->add_option("--query", a.query,
                   "what each state's check computes: all, or a comma-separated list of "
                   "collision (the robot against the map, stopping at the first obstacle: the "
                   "cheapest), self (the robot's link pairs against each other, FCL) and "
                   "clearance (the distance from every shape to the map: a nearest-obstacle "
                   "search per shape, the dearest); what is not asked for is reported as not "
                   "computed")
      ->capture_default_str();
  sub_->add_flag("--fcl", a.fcl,
                 "with the collision query: also ask FCL (the reference engine, slow: its "
                 "geometry is made per state) and show its verdict beside ours");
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
    check::StateCheckOptions options;
    options.query = check::Query::parse(a.query, Location{"--query", std::nullopt, {}});
    options.fcl_cross_check = a.fcl;
    if (a.fcl && !options.query.collision)
      throw ConfigError("asks FCL for the map collision, which --query " + a.query +
                            " leaves out: add collision to --query",
                        Location{"--fcl", std::nullopt, {}});
    // Every input but the map is read and checked first: loading a map takes seconds, and bad
    // input must fail at once.
    const robot::RobotModel robot = robot::loadRobot(a.robot);
    check::PathCheckOptions po;
    std::optional<ProcessPath> path;
    std::vector<check::WrittenState> states;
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
      states.push_back({"state", check::splitJointValues(a.joints),
                        joints(a.joints, robot, Location{"--joints", std::nullopt, {}})});
    } else {
      states = check::readStatesFile(a.states, robot.dof(), robot.name(), a.max_poses);
    }

    // The map is read once per command, whatever the number of states or poses.
    const auto read_start = std::chrono::steady_clock::now();
    const auto tree = readMapShowingProgress(a.map, "check: reading the map");
    const check::StateChecker checker(robot, *tree, options);
    const double read_s = secondsSince(read_start);

    if (path) {
      ProgressLine line("check --path", spdlog::should_log(spdlog::level::info));
      line.start();
      const check::PathCheck result = check::checkPath(checker, *path, po, line.callback());
      line.finish();
      logTiming(read_s, result.poses, "poses", result.seconds);
      if (a.json) {
        nlohmann::json out = toJson(result);
        out["map_read_s"] = read_s;
        out["map"] = a.map;
        out["robot"] = a.robot;
        out["path"] = a.path;
        out["step_m"] = po.step_m;
        std::cout << out.dump(2) << "\n";
      } else {
        const check::Query& q = result.query;
        std::printf("%s: %zu tool poses every %.2f mm: %zu unreachable, ", a.path.c_str(),
                    result.poses, po.step_m * 1e3, result.unreachable);
        if (q.collision) std::printf("%zu colliding, ", result.colliding);
        if (q.self) std::printf("%zu self-colliding, ", result.self_colliding);
        std::printf("%zu joint jumps (max %.1f deg); ", result.jumps,
                    result.max_joint_jump_rad * 180.0 / M_PI);
        if (q.clearance && result.min_clearance_m)
          std::printf("min clearance %.1f mm; ", *result.min_clearance_m * 1e3);
        else if (q.clearance)
          std::printf("min clearance beyond %.0f mm; ", options.max_clearance_m * 1e3);
        if (!q.skippedText().empty()) std::printf("not computed: %s; ", q.skippedText().c_str());
        std::printf("%.2f s\n", result.seconds);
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
    results.reserve(states.size());
    {
      ProgressLine line("check --states", spdlog::should_log(spdlog::level::info));
      line.start();
      const ProgressCallback progress = line.callback();
      ProgressTicker ticker(progress, states.size(), "states", 8);
      const auto check_start = std::chrono::steady_clock::now();
      for (const auto& state : states) {
        results.push_back(checker.check(state.q));
        ticker.tick();
      }
      const double check_s = secondsSince(check_start);
      line.finish();
      logTiming(read_s, states.size(), "states", check_s);
    }
    for (std::size_t i = 0; i < states.size(); ++i) {
      const check::WrittenState& state = states[i];
      const check::StateCheck& r = results[i];
      all_free = all_free && r.free();
      if (a.json) {
        nlohmann::json j = toJson(r);
        j["state"] = state.label;
        j["joints"] = state.written;
        for (Eigen::Index k = 0; k < state.q.size(); ++k)
          j["joints_deg"].push_back(state.q[k] * 180.0 / M_PI);
        out.push_back(j);
      } else {
        printState(state.label, r);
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
