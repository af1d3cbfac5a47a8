#pragma once
/// Collision workloads from real robots, for the collision tests and benchmark: the shipped
/// cellmap_arm and the ROS-Industrial KUKA KR 16-2 and ABB IRB 2400 of ../shared/data/robots,
/// each standing where cellmap_arm stands in the box_on_pallet cell with the same torch, and
/// their states around the part:
///   arm states  random joint vectors within the limits, kept when the TCP lies in a box around
///               the part and the arm does not collide with itself (rejection sampling)
///   path sweep  a tool pose every `step` along the path (torch down, TCP z along world -z,
///               unless the waypoints give orientations: slerp between them), IK nearest to the
///               previous joint vector among the solutions free of self-collision
/// A state is the robot's world shapes, tool first, then the links from the flange to the base
/// (the likeliest to collide first: the query stops at the first obstacle).
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "pipeline/core/process_path.hpp"
#include "stages/collision/shapes.hpp"
#include "stages/multimap/multimap.hpp"
#include "stages/robot/robot_model.hpp"

namespace cellmap::collision::test {

using State = std::vector<Shape>;  ///< one query: any shape colliding is a collision

/// The robots: "cellmap_arm" (datasets/robots/cellmap_arm/robot.yaml), "kuka_kr16_2" and
/// "abb_irb2400" (a ROBOT.yaml written into `folder` with cellmap_arm's base pose and torch; the
/// ABB ignores [[link_4, link_6]]). Empty for a shared robot when ../shared/data/robots is absent.
[[nodiscard]] std::optional<robot::RobotModel> cellRobot(const std::string& name,
                                                         const std::filesystem::path& folder);

/// The robot's world shapes at q, tool first, then the links from the flange to the base.
[[nodiscard]] State stateShapes(const robot::RobotModel& robot, const robot::JointVector& q);
/// Only the world poses of those shapes, in the same order (the geometry stays the robot's).
[[nodiscard]] std::vector<Pose> statePoses(const robot::RobotModel& robot,
                                           const robot::JointVector& q);

/// One robot's states as the queries take them: its shapes (geometry and order fixed, made once
/// per robot as a planner does) and their world poses per state.
struct Workload {
  std::string name;
  std::vector<Shape> shapes;
  std::vector<std::vector<Pose>> poses;  ///< per state, one per shape
};

/// The workload of the robot's states (not empty).
[[nodiscard]] Workload workload(const std::string& name, const robot::RobotModel& robot,
                                const std::vector<robot::JointVector>& qs);

struct Sampled {
  std::vector<robot::JointVector> q;
  std::size_t tried = 0;           ///< joint vectors drawn
  std::size_t self_colliding = 0;  ///< TCP in the box but colliding with itself (dropped)
};

/// `n` joint vectors within the limits whose TCP lies in [box_min, box_max] (world) and that are
/// free of self-collision; stops after `max_tries` draws.
[[nodiscard]] Sampled armStatesAround(const robot::RobotModel& robot, std::mt19937& rng,
                                      const Eigen::Vector3d& box_min,
                                      const Eigen::Vector3d& box_max, std::size_t n,
                                      std::size_t max_tries = 20000000);

/// The tool poses every `step_m` along the path (both ends included): positions linear per
/// segment, orientation the waypoints' (slerp) where every waypoint has one, else torch down.
[[nodiscard]] std::vector<Pose> toolPosesAlong(const ProcessPath& path, double step_m);

struct Sweep {
  std::vector<robot::JointVector> q;  ///< one per reachable pose, in path order
  std::size_t poses = 0;
  std::size_t unreachable = 0;  ///< poses without an IK solution free of self-collision
};

/// The arm along the poses: IK, the solution free of self-collision nearest to the previous one
/// (the first pose: nearest to the zero vector).
[[nodiscard]] Sweep sweepAlong(const robot::RobotModel& robot, const std::vector<Pose>& poses);

/// The box around both of box_on_pallet's world paths (case 1 and 2) grown by `margin_m`.
void boxAroundPaths(const std::vector<ProcessPath>& paths, double margin_m, Eigen::Vector3d& min,
                    Eigen::Vector3d& max);

/// Whether the closed cube [min, max] meets the Multimap's innermost area (its areas at the
/// depth of the first radius): where its voxels are the finest it keeps.
[[nodiscard]] bool inInnermostArea(const multimap::Multimap& map, const Eigen::Vector3d& min,
                                   const Eigen::Vector3d& max);

/// The states at and around a contact boundary between two joint vectors: `verdict` (true:
/// colliding) bisected along q0 + t (q1 - q0) from a free q0 to a colliding q1 until the bracket
/// is below 1e-15 in t, then the states whose shapes lie `offsets_m` farther in and out (each
/// offset the largest motion of any shape point, estimated at the boundary), and both ends of
/// the final bracket.
template <typename Verdict>
std::vector<robot::JointVector> statesAtContact(const robot::RobotModel& robot,
                                                const robot::JointVector& q0,
                                                const robot::JointVector& q1, Verdict verdict,
                                                const std::vector<double>& offsets_m);

/// The largest distance a point of the robot's shapes (hull vertices, box corners, capsule and
/// sphere centres) moves per unit of t along q0 + t (q1 - q0) at t.
[[nodiscard]] double motionPerUnit(const robot::RobotModel& robot, const robot::JointVector& q0,
                                   const robot::JointVector& q1, double t);

template <typename Verdict>
std::vector<robot::JointVector> statesAtContact(const robot::RobotModel& robot,
                                                const robot::JointVector& q0,
                                                const robot::JointVector& q1, Verdict verdict,
                                                const std::vector<double>& offsets_m) {
  double lo = 0.0, hi = 1.0;
  const auto at = [&](double t) -> robot::JointVector { return q0 + t * (q1 - q0); };
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (verdict(at(mid)) ? hi : lo) = mid;
  }
  std::vector<robot::JointVector> out{at(lo), at(hi)};
  const double speed = motionPerUnit(robot, q0, q1, hi);
  if (!(speed > 0.0)) return out;
  for (const double d : offsets_m) {
    out.push_back(at(hi + d / speed));
    out.push_back(at(lo - d / speed));
  }
  return out;
}

/// What two engines said at contact boundaries.
struct ContactComparison {
  std::size_t states = 0;
  std::size_t reference_only = 0;  ///< the reference says colliding, ours free
  std::size_t ours_only = 0;       ///< ours says colliding, the reference free
};

/// The contact boundaries between free[p] and colliding[p] (for the first `pairs`), as each
/// engine finds them (statesAtContact, 0, 1e-12, 1e-9 and 1e-6 m in and out), every state there
/// asked of both; `visit(q, ours_verdict)` sees each state.
template <typename Reference, typename Ours, typename Visit>
ContactComparison compareAtContact(const robot::RobotModel& robot,
                                   const std::vector<robot::JointVector>& free,
                                   const std::vector<robot::JointVector>& colliding,
                                   std::size_t pairs, Reference reference, Ours ours, Visit visit) {
  const std::vector<double> offsets{0.0, 1e-12, 1e-9, 1e-6};
  ContactComparison c;
  for (std::size_t p = 0; p < pairs && p < free.size() && p < colliding.size(); ++p) {
    for (const bool by_reference : {true, false}) {
      const auto at = by_reference
                          ? statesAtContact(robot, free[p], colliding[p], reference, offsets)
                          : statesAtContact(robot, free[p], colliding[p], ours, offsets);
      for (const auto& q : at) {
        ++c.states;
        const bool o = ours(q), r = reference(q);
        c.reference_only += r && !o;
        c.ours_only += o && !r;
        visit(q, o);
      }
    }
  }
  return c;
}

}  // namespace cellmap::collision::test
