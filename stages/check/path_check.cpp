#include "stages/check/path_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "pipeline/core/error.hpp"
#include "pipeline/core/units.hpp"

namespace cellmap::check {

void PathCheckOptions::validate() const {
  if (!(step_m > 0.0)) throw ConfigError("must be > 0", Location{{}, std::nullopt, "step_m"});
  if (max_poses < 1) throw ConfigError("must be >= 1", Location{{}, std::nullopt, "max_poses"});
  if (!(max_joint_jump_rad > 0.0))
    throw ConfigError("must be > 0", Location{{}, std::nullopt, "max_joint_jump_rad"});
}

namespace {

Eigen::Quaterniond defaultOrientation(const PathCheckOptions& o) {
  if (o.tool_orientation) return o.tool_orientation->normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(o.heading_rad, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                            Eigen::AngleAxisd(o.tilt_rad, Eigen::Vector3d::UnitX()));
}

Pose makePose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Pose T = Pose::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = p;
  return T;
}

void keep(std::vector<PosePoint>& examples, const PosePoint& p, std::size_t max) {
  if (examples.size() < max) examples.push_back(p);
}

}  // namespace

Eigen::Quaterniond parseToolOrientation(const std::vector<std::string>& values,
                                        const Location& where, const std::string& bare_unit) {
  const auto fail = [&](const std::string& why) {
    throw ConfigError(why +
                          "; expected a quaternion [qx, qy, qz, qw] or angles [roll, pitch, yaw] "
                          "(degrees, or with a unit)",
                      where);
  };
  if (values.size() == 4) {
    double q[4] = {};
    for (std::size_t i = 0; i < 4; ++i) {
      std::size_t used = 0;
      try {
        q[i] = std::stod(values[i], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || values[i].find_first_not_of(" \t", used) != std::string::npos ||
          !std::isfinite(q[i]))
        fail("quaternion component " + std::to_string(i + 1) + " is not a number: '" + values[i] +
             "'");
    }
    const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);  // Eigen's order: w, x, y, z
    if (!(quat.norm() > 1e-9)) fail("the quaternion is zero");
    return quat.normalized();
  }
  if (values.size() == 3) {
    double a[3] = {};
    for (std::size_t i = 0; i < 3; ++i) {
      if (bare_unit.empty() && isBareNumber(values[i]))
        fail("angle " + std::to_string(i + 1) + ": " + bareNumberHint(values[i], Quantity::Angle));
      const auto v = parseQuantity(values[i], Quantity::Angle, bare_unit);
      if (!v) fail("angle " + std::to_string(i + 1) + " is not an angle: '" + values[i] + "'");
      a[i] = *v;
    }
    return Eigen::Quaterniond(Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitX()));
  }
  fail("got " + std::to_string(values.size()) + " values");
  return {};  // not reached
}

/// How many steps of at most `step_m` a segment of `length` m takes. A length within 1 nm of a
/// whole number of steps takes that number: a path read back from a file (path_world.yaml holds
/// 0.1 nm) samples the same poses as the path it was written from. A double: a huge count is
/// refused by the caller before it becomes an integer.
static double segmentSteps(double length, double step_m) {
  constexpr double kLengthTolerance = 1e-9;  // m
  return std::ceil(std::max(0.0, length - kLengthTolerance) / step_m);
}

double countPathPoses(const ProcessPath& path, double step_m) {
  const auto& w = path.waypoints;
  if (w.size() <= 1) return static_cast<double>(w.size());
  double count = 1.0;
  for (std::size_t s = 0; s + 1 < w.size(); ++s)
    count += segmentSteps((w[s + 1].position - w[s].position).norm(), step_m);
  return count;
}

std::vector<std::pair<std::size_t, Pose>> samplePath(const ProcessPath& path,
                                                     const PathCheckOptions& options) {
  options.validate();
  if (path.frame != ProcessPath::Frame::World)
    throw ConfigError("the path is in the part frame; the map is in the world: give a world path",
                      Location{{}, std::nullopt, "path"});
  const double count = countPathPoses(path, options.step_m);
  if (!(count <= static_cast<double>(options.max_poses))) {
    double length = 0.0;
    for (std::size_t s = 0; s + 1 < path.waypoints.size(); ++s)
      length += (path.waypoints[s + 1].position - path.waypoints[s].position).norm();
    char why[256];
    std::snprintf(why, sizeof why,
                  "%.6g m between tool poses along the path's %.6g m would make %.4g tool poses, "
                  "more than the limit of %zu (%s); give a larger %s or raise %s",
                  options.step_m, length, count, options.max_poses, options.max_poses_key.c_str(),
                  options.step_key.c_str(), options.max_poses_key.c_str());
    throw ConfigError(why, Location{{}, std::nullopt, options.step_key});
  }
  const Eigen::Quaterniond fallback = defaultOrientation(options);
  const auto& w = path.waypoints;
  std::vector<std::pair<std::size_t, Pose>> out;
  if (w.size() == 1) {
    out.emplace_back(0, makePose(w[0].position, w[0].orientation.value_or(fallback)));
    return out;
  }
  for (std::size_t s = 0; s + 1 < w.size(); ++s) {
    const Waypoint& a = w[s];
    const Waypoint& b = w[s + 1];
    const double length = (b.position - a.position).norm();
    const auto n = static_cast<std::size_t>(segmentSteps(length, options.step_m));
    // Each segment after the first starts at the previous one's end, which is already checked.
    for (std::size_t i = s == 0 ? 0 : 1; i <= n; ++i) {
      const double t = n == 0 ? 1.0 : static_cast<double>(i) / static_cast<double>(n);
      Eigen::Quaterniond q = fallback;
      if (a.orientation && b.orientation)
        q = a.orientation->slerp(t, *b.orientation);
      else if (a.orientation || b.orientation)
        q = a.orientation ? *a.orientation : *b.orientation;
      out.emplace_back(s, makePose(a.position + t * (b.position - a.position), q));
    }
  }
  return out;
}

std::vector<std::optional<robot::JointVector>> solveAlong(
    const robot::RobotModel& robot, const std::vector<std::pair<std::size_t, Pose>>& poses,
    const robot::JointVector& home) {
  std::vector<std::optional<robot::JointVector>> out;
  robot::JointVector previous = home;
  for (const auto& pose : poses) {
    const std::vector<robot::JointVector> solutions = robot.inverse(pose.second);
    if (solutions.empty()) {
      out.emplace_back();
      continue;
    }
    previous = robot::nearest(solutions, previous);
    out.emplace_back(previous);
  }
  return out;
}

PathCheck checkPath(const StateChecker& checker, const ProcessPath& path,
                    const PathCheckOptions& options, const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  const robot::RobotModel& robot = checker.robot();
  robot::JointVector previous = options.home.size() == 0 ? robot.homeOrZero() : options.home;
  if (static_cast<std::size_t>(previous.size()) != robot.dof())
    throw ConfigError("expected " + std::to_string(robot.dof()) + " joint values, got " +
                          std::to_string(previous.size()),
                      Location{{}, std::nullopt, "home"});
  PathCheck r;
  r.query = checker.options().query;
  const auto poses = samplePath(path, options);
  const auto solved = solveAlong(robot, poses, previous);
  bool have_previous = false;
  ProgressTicker ticker(progress, poses.size(), "poses", 8);
  for (std::size_t i = 0; i < poses.size(); ++i, ticker.tick()) {
    PosePoint p;
    p.index = i;
    p.segment = poses[i].first;
    p.T_world_tcp = poses[i].second;
    ++r.poses;
    if (!solved[i]) {
      ++r.unreachable;
      keep(r.unreachable_examples, p, options.max_examples);
      continue;
    }
    p.reachable = true;
    p.q = *solved[i];
    if (have_previous) {
      p.joint_jump_rad = (p.q - previous).cwiseAbs().maxCoeff();
      r.max_joint_jump_rad = std::max(r.max_joint_jump_rad, p.joint_jump_rad);
      p.jump = p.joint_jump_rad > options.max_joint_jump_rad;
    }
    previous = p.q;
    have_previous = true;
    p.state = checker.check(p.q);
    if (p.state.clearance_m && (!r.min_clearance_m || *p.state.clearance_m < *r.min_clearance_m))
      r.min_clearance_m = p.state.clearance_m;
    // At contact ours is the more conservative by design (kContactToleranceM); only FCL finding
    // a collision ours misses is a disagreement.
    if (p.state.fcl_collides && *p.state.fcl_collides && !p.state.collides) ++r.fcl_disagreements;
    if (p.state.fcl_collides && !*p.state.fcl_collides && p.state.collides) ++r.fcl_free_ours_not;
    if (p.state.collides) {
      ++r.colliding;
      keep(r.colliding_examples, p, options.max_examples);
    }
    if (p.state.self_collision) {
      ++r.self_colliding;
      keep(r.self_colliding_examples, p, options.max_examples);
    }
    if (p.jump) {
      ++r.jumps;
      keep(r.jump_examples, p, options.max_examples);
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace cellmap::check
