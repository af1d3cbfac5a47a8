#include "stages/check/stage/check_stages.hpp"

#include <cmath>
#include <cstdio>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/units.hpp"
#include "stages/mapping/mapping_stages.hpp"
#include "stages/multimap/stage/multimap_stages.hpp"
#include "stages/robot/robot_yaml.hpp"

namespace cellmap {

namespace {

constexpr double kDeg = 180.0 / M_PI;

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

namespace {

/// What was asked, and what was not (the keys of a part not asked for are left out).
void putQuery(nlohmann::json& j, const check::Query& query) {
  j["query"] = query.names();
  if (!query.skipped().empty()) j["not_computed"] = query.skipped();
}

}  // namespace

nlohmann::json toJson(const check::StateCheck& s) {
  nlohmann::json j;
  j["free"] = s.free();
  j["within_limits"] = s.within_limits;
  putQuery(j, s.query);
  if (s.query.collision) {
    j["collides"] = s.collides;
    if (s.collides) {
      j["link"] = s.link;
      j["voxel"] = {
          {"center_m", vec(s.voxel.center)}, {"size_m", s.voxel.size_m}, {"depth", s.voxel.depth}};
    }
  }
  if (s.query.self)
    j["self_collision"] = s.self_collision
                              ? nlohmann::json{s.self_collision->first, s.self_collision->second}
                              : nlohmann::json(nullptr);
  if (s.query.clearance) {
    j["clearance_m"] = s.clearance_m ? nlohmann::json(*s.clearance_m) : nlohmann::json(nullptr);
    if (s.clearance_m) j["clearance_link"] = s.clearance_link;
    j["clearance_shapes"] = s.clearance_shapes;
  }
  if (s.fcl_collides) j["fcl_collides"] = *s.fcl_collides;
  return j;
}

nlohmann::json toJson(const check::PosePoint& p) {
  nlohmann::json j;
  j["index"] = p.index;
  j["segment"] = p.segment;
  j["position_m"] = vec(p.T_world_tcp.translation());
  const Eigen::Quaterniond q(p.T_world_tcp.rotation());
  j["orientation"] = {q.x(), q.y(), q.z(), q.w()};
  j["reachable"] = p.reachable;
  if (!p.reachable) return j;
  for (Eigen::Index i = 0; i < p.q.size(); ++i) j["joints_deg"].push_back(p.q[i] * kDeg);
  j["state"] = toJson(p.state);
  j["joint_jump_deg"] = p.joint_jump_rad * kDeg;
  return j;
}

nlohmann::json toJson(const check::PathCheck& c) {
  nlohmann::json j;
  j["ok"] = c.ok();
  j["poses"] = c.poses;
  j["unreachable"] = c.unreachable;
  putQuery(j, c.query);
  if (c.query.collision) j["colliding"] = c.colliding;
  if (c.query.self) j["self_colliding"] = c.self_colliding;
  j["joint_jumps"] = c.jumps;
  j["max_joint_jump_deg"] = c.max_joint_jump_rad * kDeg;
  if (c.query.clearance)
    j["min_clearance_m"] = c.min_clearance_m ? nlohmann::json(*c.min_clearance_m) : nullptr;
  if (c.fcl_disagreements > 0) j["fcl_disagreements"] = c.fcl_disagreements;
  if (c.fcl_free_ours_not > 0) j["fcl_free_at_contact"] = c.fcl_free_ours_not;
  j["seconds"] = c.seconds;
  const auto list = [](const std::vector<check::PosePoint>& points) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& p : points) a.push_back(toJson(p));
    return a;
  };
  j["first_unreachable"] = list(c.unreachable_examples);
  if (c.query.collision) j["first_colliding"] = list(c.colliding_examples);
  if (c.query.self) j["first_self_colliding"] = list(c.self_colliding_examples);
  j["first_joint_jumps"] = list(c.jump_examples);
  return j;
}

namespace {

/// plan.check_path: the path's tool poses, IK, and each state against the map and itself.
class CheckPathStage final : public Stage {
 public:
  struct Config {
    std::filesystem::path robot;
    std::string map = "multimap";
    std::string multimap = "multimap";
    check::PathCheckOptions options;
    check::StateCheckOptions state;
    std::string query = "all";
    std::vector<std::string> home;
    std::vector<std::string> tool_orientation;
    int examples = 5;
    int max_poses = static_cast<int>(check::PathCheckOptions::kDefaultMaxPoses);
    std::string file = "path_check.json";
    std::string on_failure = "warn";
    void visit(FieldVisitor& v) {
      v.inputFile("robot", robot, "the ROBOT.yaml (datasets/robots/README.md)");
      v.choice("map", map, {"multimap", "source"},
               "which map to check against: the Multimap, or the full-resolution octree");
      v.text("multimap", multimap, "the Multimap artifact's name (with map: multimap)");
      v.length("step", options.step_m, "distance between checked tool poses along the path",
               Range::positive());
      v.textList("home", home,
                 "joint vector the first pose's IK solution is chosen nearest to, each angle with "
                 "its unit: [0, -90 deg, 90 deg, 0, 0, 0] (default: the ROBOT.yaml's home, else "
                 "all zeros); later poses: "
                 "nearest the previous one");
      v.angle("heading", options.heading_rad,
              "tool orientation where no waypoint gives one: the torch down (TCP z along world "
              "-z), turned by this about world z ...");
      v.angle("tilt", options.tilt_rad, "... and tilted by this about the TCP's x axis");
      v.textList("tool_orientation", tool_orientation,
                 "instead of heading and tilt: the TCP's world orientation where no waypoint "
                 "gives one, [qx, qy, qz, qw] or [roll, pitch, yaw] about world x, y, z (each "
                 "with its unit); the torch down is [180 deg, 0, 0] (default: empty, heading and "
                 "tilt)");
      v.angle("max_joint_jump", options.max_joint_jump_rad,
              "a larger change of a joint between neighbouring poses is a jump (a configuration "
              "flip)",
              Range::positive());
      v.text("query", query,
             "what each pose's state check computes: all, or a comma-separated list of collision "
             "(the robot against the map, stops at the first obstacle: the cheapest), self (the "
             "robot against itself) and clearance (the distance from every shape to the map: a "
             "nearest-obstacle search per shape, the dearest); what is not asked for is left out "
             "of path_check.json, not reported as free");
      v.length("max_clearance", state.max_clearance_m,
               "obstacles farther than this do not count for the clearance", Range::positive());
      v.flag("fcl", state.fcl_cross_check,
             "also ask FCL for every pose (slow); a collision FCL finds and the octree collider "
             "does not is an error (the other way round, at contact, is by design: "
             "fcl_free_at_contact counts them)");
      v.integer("examples", examples, "offending poses listed per class", Range::atLeast(0));
      v.integer("max_poses", max_poses,
                "the most tool poses the path may make at `step`; a longer path or a smaller "
                "step is refused before any is checked",
                Range::atLeast(1));
      v.text("file", file, "the result's file name in the output folder");
      v.choice("on_failure", on_failure, {"warn", "stop"},
               "an unreachable, colliding or self-colliding pose or a joint jump: a warning, or "
               "the run fails (nothing written)");
      options.max_examples = static_cast<std::size_t>(std::max(0, examples));
      options.max_poses = static_cast<std::size_t>(std::max(1, max_poses));
    }
    void check(ConfigCheck& c) const {
      c.require(!robot.empty(), "robot", "must name a ROBOT.yaml");
      try {
        (void)check::Query::parse(query, {});
      } catch (const ConfigError& e) {
        c.require(false, "query", e.message());
      }
      c.require(!file.empty() && file.find('/') == std::string::npos, "file",
                "must be a plain file name");
      for (const auto& h : home)
        c.require(
            parseWithUnit(h, Quantity::Angle).has_value(), "home",
            isBareNumber(h) ? bareNumberHint(h, Quantity::Angle) : "'" + h + "' is not an angle");
      if (!tool_orientation.empty()) {
        try {
          (void)check::parseToolOrientation(tool_orientation, {}, "");
        } catch (const ConfigError& e) {
          c.require(false, "tool_orientation", e.message());
        }
        c.require(options.heading_rad == 0.0 && options.tilt_rad == 0.0, "tool_orientation",
                  "replaces heading and tilt: give either");
      }
      checkOptions(c, options, [](const std::string& key) {
        if (key == "max_poses") return key;
        return key == "step_m" ? std::string("step") : std::string("max_joint_jump");
      });
    }
  };
  explicit CheckPathStage(Config config) : config_(std::move(config)) {}
  std::vector<Port> inputs() const override {
    std::vector<Port> in{port<ProcessPath>("path")};
    if (config_.map == "source")
      in.push_back(port<octomap::OcTree>("octree"));
    else
      in.push_back(port<multimap::Multimap>(config_.multimap));
    return in;
  }
  std::vector<Port> outputs() const override { return {}; }

  void run(StageContext& ctx) override {
    const auto& path = ctx.artifacts().get<ProcessPath>("path");
    if (path.frame == ProcessPath::Frame::Part)
      throw ConfigError(
          "the process path is in the part frame: run a localization stage (localize.*) before "
          "plan.check_path, or give profiles.path a world-frame path",
          Location{{}, std::nullopt, "path"});
    const octomap::OcTree& map =
        config_.map == "source" ? ctx.artifacts().get<octomap::OcTree>("octree")
                                : *ctx.artifacts().get<multimap::Multimap>(config_.multimap).tree;
    const robot::RobotModel robot = robot::loadRobot(config_.robot);
    check::PathCheckOptions options = config_.options;
    if (!config_.home.empty()) {
      options.home = check::parseJointVector(config_.home, Location{{}, std::nullopt, "home"}, "");
      if (static_cast<std::size_t>(options.home.size()) != robot.dof())
        throw ConfigError("expected " + std::to_string(robot.dof()) + " joint values for " +
                              robot.name() + ", got " + std::to_string(options.home.size()),
                          Location{{}, std::nullopt, "home"});
    }
    if (!config_.tool_orientation.empty())
      options.tool_orientation = check::parseToolOrientation(
          config_.tool_orientation, Location{{}, std::nullopt, "tool_orientation"}, "");
    check::StateCheckOptions state = config_.state;
    state.query = check::Query::parse(config_.query, Location{{}, std::nullopt, "query"});
    const check::StateChecker checker(robot, map, state);
    const check::PathCheck result =
        check::checkPath(checker, path, options, ctx.progressCallback());
    nlohmann::json j = toJson(result);
    j["robot"] = config_.robot.string();
    j["map"] = config_.map;
    j["step_m"] = options.step_m;
    if (result.fcl_disagreements > 0)
      throw Error("FCL finds a collision the octree collider does not at " +
                  std::to_string(result.fcl_disagreements) + " tool poses");
    writeTextAtomically(ctx.output(config_.file), j.dump(2) + "\n");
    nlohmann::json stats = j;
    for (const char* key :
         {"first_unreachable", "first_colliding", "first_self_colliding", "first_joint_jumps"})
      stats.erase(key);
    ctx.stats() = stats;
    const std::string map_name = config_.map == "source"     ? "the map"
                                 : config_.map == "multimap" ? "the Multimap"
                                                             : "the Multimap '" + config_.map + "'";
    if (!result.ok()) {
      const std::string message =
          "the path is not feasible for " + robot.name() + " on " + map_name + ": of " +
          std::to_string(result.poses) + " tool poses, " + std::to_string(result.unreachable) +
          " unreachable, " +
          (result.query.collision ? std::to_string(result.colliding) + " colliding with the map"
                                  : std::string("the map collision not checked")) +
          ", " +
          (result.query.self ? std::to_string(result.self_colliding) + " self-colliding"
                             : std::string("self-collision not checked")) +
          ", " + std::to_string(result.jumps) + " joint jumps (" + config_.file + ")";
      if (config_.on_failure == "stop") throw Error(message);
      ctx.judge(false, message);
    } else {
      char clearance[64] = "";
      if (result.min_clearance_m)
        std::snprintf(clearance, sizeof clearance, ", %.1f mm clearance",
                      *result.min_clearance_m * 1e3);
      ctx.judge(true, "the path is feasible for " + robot.name() + " on " + map_name + ": " +
                          std::to_string(result.poses) + " tool poses reachable and free" +
                          clearance +
                          (result.query.skippedText().empty()
                               ? std::string()
                               : ", not checked: " + result.query.skippedText()) +
                          " (" + config_.file + ")");
    }
  }

 private:
  Config config_;
};

}  // namespace

void registerCheckStages(Registry& registry) {
  registry.add(stageInfo<CheckPathStage>(
      "plan.check_path",
      "the process path's tool poses (IK) for a robot, checked against the map and itself"));
}

}  // namespace cellmap
