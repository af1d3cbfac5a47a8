#include "stages/planning/process_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <variant>

#include "pipeline/core/error.hpp"
#include "stages/collision/fcl_reference.hpp"

namespace cellmap::planning {

struct RobotStateChecker::Fcl {
  explicit Fcl(const octomap::OcTree& map) : octree(map) {}
  collision::FclOctree octree;
  mutable std::vector<collision::FclShape> shapes;  ///< one per part, moved per check
};

RobotStateChecker::RobotStateChecker(const robot::RobotModel& robot, const octomap::OcTree& map,
                                     MapEngine engine)
    : robot_(robot), prepared_(robot), collider_(map), self_(robot) {
  if (engine == MapEngine::Fcl) {
    fcl_ = std::make_unique<Fcl>(map);
    for (const auto& part : prepared_.parts()) fcl_->shapes.emplace_back(part.shape);
  }
  placed_.reserve(prepared_.parts().size());
}

RobotStateChecker::~RobotStateChecker() = default;

bool RobotStateChecker::freeOfMap(const Joints& q) const {
  ++checks_;
  if (fcl_) {
    const std::vector<Pose> T_world_shape = prepared_.poses(q);
    for (std::size_t k = 0; k < T_world_shape.size(); ++k) {
      fcl_->shapes[k].setPose(T_world_shape[k]);
      if (fcl_->octree.collides(fcl_->shapes[k])) return false;
    }
    return true;
  }
  prepared_.place(q, placed_);
  return !collider_.collides(placed_).collides;
}

std::string RobotStateChecker::explain(const Joints& q) const {
  std::vector<collision::PlacedShape> placed;
  prepared_.place(q, placed);
  const collision::CollisionResult r = collider_.collides(placed);
  if (!r.collides) return "free";
  const Eigen::Vector3d& c = r.voxel.center;
  char text[160];
  std::snprintf(text, sizeof text, "%s touches the %.1f mm voxel at (%.4f, %.4f, %.4f)",
                prepared_.linkName(static_cast<std::size_t>(r.shape_index)).c_str(),
                r.voxel.size_m * 1e3, c.x(), c.y(), c.z());
  return text;
}

bool RobotStateChecker::free(const Joints& q) const {
  return freeOfMap(q) && !self_.check(q, true).collides();
}

namespace {

/// The points (with a radius each) that bound a shape, in its owner's frame.
void extremePoints(const collision::Shape& s,
                   std::vector<std::pair<Eigen::Vector3d, double>>& out) {
  std::visit(
      [&](const auto& g) {
        using G = std::decay_t<decltype(g)>;
        if constexpr (std::is_same_v<G, collision::Sphere>) {
          out.emplace_back(s.pose.translation(), g.radius);
        } else if constexpr (std::is_same_v<G, collision::Capsule>) {
          for (const double end : {-0.5, 0.5})
            out.emplace_back(s.pose * Eigen::Vector3d(0, 0, end * g.length), g.radius);
        } else if constexpr (std::is_same_v<G, collision::Box>) {
          for (int c = 0; c < 8; ++c) {
            const Eigen::Vector3d corner((c & 1 ? 0.5 : -0.5) * g.size.x(),
                                         (c & 2 ? 0.5 : -0.5) * g.size.y(),
                                         (c & 4 ? 0.5 : -0.5) * g.size.z());
            out.emplace_back(s.pose * corner, 0.0);
          }
        } else {
          for (const auto& v : g.vertices) out.emplace_back(s.pose * v, 0.0);
        }
      },
      s.geometry);
}

}  // namespace

RobotMotion::RobotMotion(const robot::RobotModel& robot) : robot_(robot) {
  const auto& links = robot.links();
  for (std::size_t l = 0; l < links.size(); ++l) {
    std::vector<std::pair<Eigen::Vector3d, double>> points;
    for (const auto& s : links[l].shapes) extremePoints(s, points);
    if (robot.linkIndex(robot::kToolLink) == static_cast<int>(l))
      points.emplace_back(
          (robot.linkPoses(Joints::Zero(static_cast<Eigen::Index>(robot.dof())))[l].inverse() *
           robot.T_world_tcp(Joints::Zero(static_cast<Eigen::Index>(robot.dof()))))
              .translation(),
          0.0);
    if (points.empty()) continue;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const auto& [p, r] : points) {
      lo = lo.cwiseMin(p - Eigen::Vector3d::Constant(r));
      hi = hi.cwiseMax(p + Eigen::Vector3d::Constant(r));
    }
    Bound b{static_cast<int>(l), 0.5 * (lo + hi), 0.0};
    for (const auto& [p, r] : points) b.radius = std::max(b.radius, (p - b.center).norm() + r);
    bounds_.push_back(b);
  }
}

double RobotMotion::operator()(const Joints& a, const Joints& b) const {
  const std::vector<Pose> Ta = robot_.linkPoses(a), Tb = robot_.linkPoses(b);
  double most = 0.0;
  for (const Bound& bound : bounds_) {
    const Pose& A = Ta[static_cast<std::size_t>(bound.link)];
    const Pose& B = Tb[static_cast<std::size_t>(bound.link)];
    const double angle = Eigen::AngleAxisd(A.linear().transpose() * B.linear()).angle();
    most = std::max(most, (B * bound.center - A * bound.center).norm() +
                              bound.radius * 2.0 * std::sin(0.5 * angle));
  }
  return most;
}

Pose torchDown(const Eigen::Vector3d& position, double heading_rad) {
  Pose T = Pose::Identity();
  T.linear() = (Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = position;
  return T;
}

std::vector<PathSample> samplePath(const ProcessPath& path, double step_m, double heading_rad) {
  if (!(std::isfinite(step_m) && step_m > 0.0))
    throw InputError("the path sample step must be > 0, got " + std::to_string(step_m));
  if (path.waypoints.size() < 2) throw InputError("a process path needs at least 2 waypoints");
  const auto pose = [&](const Waypoint& w, const Eigen::Vector3d& at) {
    Pose T = torchDown(at, heading_rad);
    if (w.orientation) T.linear() = w.orientation->normalized().toRotationMatrix();
    return T;
  };
  // Counted before any is made: a 1e6 m segment at 1 mm would not fit in memory.
  double count = 1.0;
  for (std::size_t s = 0; s + 1 < path.waypoints.size(); ++s)
    count += std::max(
        1.0,
        std::ceil((path.waypoints[s + 1].position - path.waypoints[s].position).norm() / step_m));
  if (!(count <= kMaxPathSamples))
    throw InputError("the path at a sample step of " + std::to_string(step_m) + " m makes " +
                     std::to_string(count) + " samples, more than " +
                     std::to_string(static_cast<long>(kMaxPathSamples)) +
                     "; give a larger step or a shorter path");
  std::vector<PathSample> out{{pose(path.waypoints[0], path.waypoints[0].position), 0}};
  for (std::size_t s = 0; s + 1 < path.waypoints.size(); ++s) {
    const Waypoint& a = path.waypoints[s];
    const Waypoint& b = path.waypoints[s + 1];
    const int pieces =
        std::max(1, static_cast<int>(std::ceil((b.position - a.position).norm() / step_m)));
    for (int k = 1; k <= pieces; ++k) {
      const double t = static_cast<double>(k) / pieces;
      PathSample sample{pose(k == pieces ? b : a, a.position + t * (b.position - a.position)), s};
      // Orientations given at both ends are interpolated (slerp).
      if (a.orientation && b.orientation)
        sample.T_world_tcp.linear() =
            a.orientation->normalized().slerp(t, b.orientation->normalized()).toRotationMatrix();
      out.push_back(sample);
    }
  }
  return out;
}

std::vector<Joints> solvePath(const robot::RobotModel& robot,
                              const robot::SelfCollisionChecker& self,
                              const std::vector<PathSample>& samples, const Joints& home,
                              double max_jump_rad) {
  std::vector<Joints> chain;
  Joints previous = home;
  for (const PathSample& s : samples) {
    std::vector<Joints> free;
    for (const auto& q : robot.inverse(s.T_world_tcp))
      if (!self.check(q, true).collides()) free.push_back(q);
    if (free.empty()) return {};
    const Joints& q = robot::nearest(free, previous);
    if (!chain.empty() && (q - previous).cwiseAbs().maxCoeff() > max_jump_rad) return {};
    chain.push_back(q);
    previous = q;
  }
  return chain;
}

std::vector<double> rankHeadings(const robot::RobotModel& robot, const ProcessPath& path,
                                 const Joints& home, double step_m,
                                 const std::vector<double>& candidates) {
  const robot::SelfCollisionChecker self(robot);
  std::vector<std::pair<double, double>> ranked;  // distance from home, heading
  for (const double heading : candidates) {
    const auto chain = solvePath(robot, self, samplePath(path, step_m, heading), home);
    if (!chain.empty()) ranked.emplace_back((chain.front() - home).norm(), heading);
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<double> out;
  for (const auto& r : ranked) out.push_back(r.second);
  return out;
}

namespace {

double pointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

/// The straight joint motion from a to b with a state at least every `step` (max over joints),
/// b included, a not.
std::vector<Joints> straight(const Joints& a, const Joints& b, double step) {
  const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / step)));
  std::vector<Joints> out;
  for (int k = 1; k <= pieces; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / pieces));
  return out;
}

}  // namespace

ProcessPlan planProcessPath(const robot::RobotModel& robot, const RobotStateChecker& checker,
                            const Joints& home, const ProcessPath& path,
                            const ProcessPlanOptions& options) {
  options.planner.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const long checks0 = checker.checks();
  ProcessPlan result;
  const auto finish = [&](std::string failure) {
    result.failure = std::move(failure);
    result.solved = result.failure.empty();
    if (!result.solved) result.path.clear();
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result.checks = checker.checks() - checks0;
    return result;
  };

  JointLimits limits{Joints(static_cast<Eigen::Index>(robot.dof())),
                     Joints(static_cast<Eigen::Index>(robot.dof()))};
  for (std::size_t j = 0; j < robot.dof(); ++j) {
    limits.lower[static_cast<Eigen::Index>(j)] = robot.joints()[j].lower;
    limits.upper[static_cast<Eigen::Index>(j)] = robot.joints()[j].upper;
  }
  if (!checker.free(home)) return finish("the home configuration collides");

  if (options.headings_rad.empty()) return finish("no torch heading to try");
  const robot::SelfCollisionChecker self(robot);
  std::vector<PathSample> samples;
  std::vector<Joints> chain;
  std::string why;
  for (const double heading : options.headings_rad) {
    why.clear();
    samples = samplePath(path, options.sample_step_m, heading);
    chain = solvePath(robot, self, samples, home);
    result.heading_rad = heading;
    if (chain.empty()) {
      why = "the path has no continuous IK solution at heading " + std::to_string(heading);
      continue;
    }
    for (std::size_t i = 0; i < chain.size() && why.empty(); ++i)
      if (!checker.free(chain[i]))
        why = "path sample " + std::to_string(i) + " collides with the map (" +
              checker.explain(chain[i]) + ")";
    if (why.empty()) break;
    chain.clear();
  }
  if (chain.empty())
    return finish(why + (options.headings_rad.size() > 1 ? " (last heading)" : ""));

  // Home to the first path pose: the planner.
  const StateCheck valid = checker.asStateCheck();
  const PlanResult home_leg = plan(limits, home, chain.front(), valid, options.planner);
  ++result.planned_legs;
  result.home_leg_s = home_leg.seconds;
  if (!home_leg.solved) return finish("no path from home to the first path pose in time");
  result.path = home_leg.path;
  result.path_start = result.path.size() - 1;

  // Along the path: straight where free, else the planner within the tolerance.
  const auto within = [&](const std::vector<Joints>& states, std::size_t segment) {
    const Eigen::Vector3d& a = path.waypoints[segment].position;
    const Eigen::Vector3d& b = path.waypoints[segment + 1].position;
    const double tolerance = path.waypoints[segment + 1].tolerance_m;
    return std::all_of(states.begin(), states.end(), [&](const Joints& q) {
      return pointSegmentDistance(robot.T_world_tcp(q).translation(), a, b) <= tolerance + 1e-9;
    });
  };
  for (std::size_t i = 1; i < chain.size(); ++i) {
    const std::size_t segment = samples[i].segment;
    std::vector<Joints> leg = straight(chain[i - 1], chain[i], options.planner.joint_step_rad);
    const bool free_straight = std::all_of(leg.begin(), leg.end(), valid);
    if (!free_straight) {
      const PlanResult r = plan(limits, chain[i - 1], chain[i], valid, options.planner);
      ++result.planned_legs;
      if (!r.solved)
        return finish("no path between path samples " + std::to_string(i - 1) + " and " +
                      std::to_string(i) + " in time");
      leg.assign(r.path.begin() + 1, r.path.end());
    }
    if (!within(leg, segment))
      return finish("the motion between path samples " + std::to_string(i - 1) + " and " +
                    std::to_string(i) + " leaves the segment's tolerance");
    result.path.insert(result.path.end(), leg.begin(), leg.end());
  }
  return finish("");
}

Recheck recheck(const robot::RobotModel& robot, const RobotStateChecker& checker,
                const std::vector<Joints>& path, double step_m) {
  const RobotMotion motion(robot);
  Recheck r;
  const std::vector<Joints> dense = densify(path, step_m, motion);
  r.states = dense.size();
  for (std::size_t i = 0; i < dense.size(); ++i) {
    if (!checker.free(dense[i])) ++r.colliding;
    if (i > 0)
      r.tcp_length_m += (robot.T_world_tcp(dense[i]).translation() -
                         robot.T_world_tcp(dense[i - 1]).translation())
                            .norm();
  }
  r.free = r.colliding == 0;
  return r;
}

}  // namespace cellmap::planning
