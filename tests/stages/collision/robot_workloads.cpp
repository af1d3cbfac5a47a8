#include "tests/stages/collision/robot_workloads.hpp"

#include <algorithm>
#include <cmath>

#include "stages/robot/robot_yaml.hpp"
#include "stages/robot/self_collision.hpp"
#include "tests/stages/robot/robot_fixtures.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::collision::test {

namespace {

// cellmap_arm's place in the cell and its torch (datasets/robots/cellmap_arm/robot.yaml), for the
// ROS-Industrial arms: their base_link has x forward and z up, as cellmap_arm's.
const char* const kCellAndTorch = R"(
base: {position: [0.0, -1.2, 0.0], orientation: [0, 0, 0.7071067811865476, 0.7071067811865476]}
tool:
  tcp: {position: [0.050572, 0.0, 0.425170], orientation: [0, 0.190809, 0, 0.981627]}
  shapes:
    - {type: box, size: [0.08, 0.08, 0.05], pose: {position: [0, 0, 0.025]}}
    - {type: capsule, radius: 22 mm, length: 210 mm, pose: {position: [0, 0, 0.175]}}
    - type: capsule
      radius: 13 mm
      length: 107 mm
      pose: {position: [0.020041, 0.0, 0.349604], orientation: [0, 0.190809, 0, 0.981627]}
)";

Pose torchDownAt(const Eigen::Vector3d& at) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = at;
  return T;
}

}  // namespace

std::optional<robot::RobotModel> cellRobot(const std::string& name,
                                           const std::filesystem::path& folder) {
  if (name == "cellmap_arm") return robot::loadRobot(cellmap::test::cellmapArmYaml());
  const std::string extra =
      std::string(kCellAndTorch) +
      (name == "abb_irb2400" ? "self_collision: {ignore: [[link_4, link_6]]}\n" : "");
  const std::filesystem::path yaml = cellmap::test::sharedRobotYaml(name, folder, extra);
  if (yaml.empty()) return std::nullopt;
  return robot::loadRobot(yaml);
}

State stateShapes(const robot::RobotModel& robot, const robot::JointVector& q) {
  const std::vector<robot::WorldShape> shapes = robot.worldShapes(q);
  State s;
  s.reserve(shapes.size());
  for (auto it = shapes.rbegin(); it != shapes.rend(); ++it) s.push_back(it->shape);
  return s;
}

std::vector<Pose> statePoses(const robot::RobotModel& robot, const robot::JointVector& q) {
  const auto poses = robot.linkPoses(q);
  const auto& links = robot.links();
  std::vector<Pose> out;
  for (std::size_t i = links.size(); i-- > 0;)
    for (auto it = links[i].shapes.rbegin(); it != links[i].shapes.rend(); ++it)
      out.push_back(poses[i] * it->pose);
  return out;
}

Workload workload(const std::string& name, const robot::RobotModel& robot,
                  const std::vector<robot::JointVector>& qs) {
  Workload w{name, stateShapes(robot, qs.front()), {}};
  for (const auto& q : qs) w.poses.push_back(statePoses(robot, q));
  return w;
}

Sampled armStatesAround(const robot::RobotModel& robot, std::mt19937& rng,
                        const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max,
                        std::size_t n, std::size_t max_tries) {
  const robot::SelfCollisionChecker checker(robot);
  Sampled out;
  while (out.q.size() < n && out.tried < max_tries) {
    ++out.tried;
    const robot::JointVector q = cellmap::test::randomJoints(robot, rng);
    const Eigen::Vector3d tcp = robot.T_world_tcp(q).translation();
    if ((tcp.array() < box_min.array()).any() || (tcp.array() > box_max.array()).any()) continue;
    if (checker.check(q, true).collides()) {
      ++out.self_colliding;
      continue;
    }
    out.q.push_back(q);
  }
  return out;
}

std::vector<Pose> toolPosesAlong(const ProcessPath& path, double step_m) {
  const auto& w = path.waypoints;
  const bool oriented =
      std::all_of(w.begin(), w.end(), [](const Waypoint& p) { return p.orientation.has_value(); });
  const auto at = [&](std::size_t seg, double t) {
    Pose T = torchDownAt(w[seg].position + t * (w[seg + 1].position - w[seg].position));
    if (oriented) T.linear() = w[seg].orientation->slerp(t, *w[seg + 1].orientation).matrix();
    return T;
  };
  std::vector<Pose> poses;
  if (w.size() == 1) {
    Pose T = torchDownAt(w[0].position);
    if (oriented) T.linear() = w[0].orientation->matrix();
    poses.push_back(T);
  }
  for (std::size_t seg = 0; seg < path.segments(); ++seg) {
    const double length = (w[seg + 1].position - w[seg].position).norm();
    const auto steps = static_cast<std::size_t>(std::ceil(length / step_m - 1e-9));
    for (std::size_t i = seg == 0 ? 0 : 1; i <= steps; ++i)
      poses.push_back(at(seg, steps == 0 ? 1.0 : std::min(1.0, i * step_m / length)));
  }
  return poses;
}

Sweep sweepAlong(const robot::RobotModel& robot, const std::vector<Pose>& poses) {
  const robot::SelfCollisionChecker checker(robot);
  Sweep out;
  robot::JointVector previous = robot::JointVector::Zero(static_cast<Eigen::Index>(robot.dof()));
  for (const Pose& T : poses) {
    ++out.poses;
    std::vector<robot::JointVector> free;
    for (auto& q : robot.inverse(T))
      if (!checker.check(q, true).collides()) free.push_back(std::move(q));
    if (free.empty()) {
      ++out.unreachable;
      continue;
    }
    previous = robot::nearest(free, previous);
    out.q.push_back(previous);
  }
  return out;
}

void boxAroundPaths(const std::vector<ProcessPath>& paths, double margin_m, Eigen::Vector3d& min,
                    Eigen::Vector3d& max) {
  min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  max = -min;
  for (const auto& path : paths)
    for (const auto& w : path.waypoints) {
      min = min.cwiseMin(w.position);
      max = max.cwiseMax(w.position);
    }
  min.array() -= margin_m;
  max.array() += margin_m;
}

bool inInnermostArea(const multimap::Multimap& map, const Eigen::Vector3d& min,
                     const Eigen::Vector3d& max) {
  const int innermost = map.plan.area_depths.front();
  return std::any_of(map.areas.begin(), map.areas.end(), [&](const multimap::Area& a) {
    return a.depth == innermost && a.shape->intersectsBox(min, max);
  });
}

namespace {

std::vector<Eigen::Vector3d> motionPoints(const robot::RobotModel& robot,
                                          const robot::JointVector& q) {
  std::vector<Eigen::Vector3d> points;
  for (const auto& ws : robot.worldShapes(q)) {
    const Pose& T = ws.shape.pose;
    if (const auto* h = std::get_if<ConvexHull>(&ws.shape.geometry)) {
      for (const auto& v : h->vertices) points.push_back(T * v);
    } else if (const auto* b = std::get_if<Box>(&ws.shape.geometry)) {
      for (int i = 0; i < 8; ++i)
        points.push_back(T *
                         Eigen::Vector3d(i & 1 ? 0.5 : -0.5, i & 2 ? 0.5 : -0.5, i & 4 ? 0.5 : -0.5)
                             .cwiseProduct(b->size));
    } else if (const auto* c = std::get_if<Capsule>(&ws.shape.geometry)) {
      points.push_back(T * Eigen::Vector3d(0, 0, -c->length / 2));
      points.push_back(T * Eigen::Vector3d(0, 0, c->length / 2));
    } else {
      points.push_back(T.translation());
    }
  }
  return points;
}

}  // namespace

double motionPerUnit(const robot::RobotModel& robot, const robot::JointVector& q0,
                     const robot::JointVector& q1, double t) {
  const double dt = 1e-6;
  const auto a = motionPoints(robot, q0 + t * (q1 - q0));
  const auto b = motionPoints(robot, q0 + (t + dt) * (q1 - q0));
  double most = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    most = std::max(most, (b[i] - a[i]).norm());
  return most / dt;
}

}  // namespace cellmap::collision::test
