#pragma once
/// Planning a robot along a process path against a map (issue 6): the state check (self-collision
/// and our octree collision query), a bound on how far any point of the robot moves between two
/// joint vectors (for re-checking a path at a tool step), and the plan itself — from a home
/// configuration to the first path pose with the joint-space planner, then from path sample to
/// path sample, the straight joint-space motion first and the planner only where it collides, the
/// TCP kept within each segment's tolerance.
///
/// The path's waypoints give positions; a waypoint without an orientation is reached with the
/// torch pointing down (TCP z along world -z) at one heading for the whole path.
#include <octomap/OcTree.h>

#include <memory>
#include <string>
#include <vector>

#include "pipeline/core/process_path.hpp"
#include "stages/check/prepared_robot.hpp"
#include "stages/collision/octree_collider.hpp"
#include "stages/planning/joint_planner.hpp"
#include "stages/robot/robot_model.hpp"
#include "stages/robot/self_collision.hpp"

namespace cellmap::planning {

/// Which engine answers the map part of a state check: ours (collision::OctreeCollider) or FCL
/// (collision::FclOctree, the reference: the same verdicts, slower; for comparisons).
enum class MapEngine { Ours, Fcl };

/// Whether a joint vector is free: no self-collision and no robot shape touching an obstacle of
/// the map (unknown space free). Shapes are prepared once; every check places them (the tool
/// first, it is the likeliest to touch the part). Counts its checks. One thread.
class RobotStateChecker {
 public:
  /// The robot and the map must outlive the checker.
  RobotStateChecker(const robot::RobotModel& robot, const octomap::OcTree& map,
                    MapEngine engine = MapEngine::Ours);
  ~RobotStateChecker();
  RobotStateChecker(const RobotStateChecker&) = delete;
  RobotStateChecker& operator=(const RobotStateChecker&) = delete;

  [[nodiscard]] bool free(const Joints& q) const;
  /// Only the map (no self-collision).
  [[nodiscard]] bool freeOfMap(const Joints& q) const;
  /// What the map check of q found (by our engine, whichever answers free()): "free", or the
  /// link and the obstacle voxel hit first.
  [[nodiscard]] std::string explain(const Joints& q) const;
  [[nodiscard]] long checks() const { return checks_; }
  [[nodiscard]] StateCheck asStateCheck() const {
    return [this](const Joints& q) { return free(q); };
  }

 private:
  const robot::RobotModel& robot_;
  check::PreparedRobot prepared_;  ///< every shape, tool first
  collision::OctreeCollider collider_;
  robot::SelfCollisionChecker self_;
  mutable std::vector<collision::PlacedShape> placed_;
  struct Fcl;  ///< with MapEngine::Fcl: the map and every shape as FCL objects
  std::unique_ptr<Fcl> fcl_;
  mutable long checks_ = 0;
};

/// An upper bound on the largest displacement of any point of the robot's shapes (and of the
/// TCP) between two joint vectors: per link, the displacement of the centre of a sphere holding
/// all its shapes plus that radius times the chord of the link's rotation, 2 sin(angle / 2).
class RobotMotion {
 public:
  explicit RobotMotion(const robot::RobotModel& robot);
  [[nodiscard]] double operator()(const Joints& a, const Joints& b) const;

 private:
  struct Bound {
    int link = 0;
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< link frame
    double radius = 0.0;
  };
  const robot::RobotModel& robot_;
  std::vector<Bound> bounds_;
};

/// The tool pose at a path position without an orientation: TCP z along world -z, its x turned by
/// `heading_rad` about the vertical.
[[nodiscard]] Pose torchDown(const Eigen::Vector3d& position, double heading_rad);

/// The most samples samplePath() makes (InputError beyond).
inline constexpr double kMaxPathSamples = 1e6;

/// Where the TCP must be along the path: every waypoint, and between them samples at most
/// `step_m` apart, each with its pose and the tolerance and segment it belongs to.
struct PathSample {
  Pose T_world_tcp = Pose::Identity();
  std::size_t segment = 0;  ///< the segment it lies on (0 = from waypoint 0 to 1)
};
[[nodiscard]] std::vector<PathSample> samplePath(const ProcessPath& path, double step_m,
                                                 double heading_rad);

/// The IK solutions along the samples: the first nearest `home`, each next nearest its
/// predecessor, each free of self-collision (the map is not asked). Empty when some sample has no
/// such solution, or consecutive solutions are more than `max_jump_rad` apart (a configuration
/// change: not a motion along the path).
[[nodiscard]] std::vector<Joints> solvePath(const robot::RobotModel& robot,
                                            const robot::SelfCollisionChecker& self,
                                            const std::vector<PathSample>& samples,
                                            const Joints& home, double max_jump_rad = 0.5);

/// The headings of `candidates` whose solvePath() chain exists, nearest home first (by the
/// joint distance from home to the chain's first solution). Empty when none has a chain.
[[nodiscard]] std::vector<double> rankHeadings(const robot::RobotModel& robot,
                                               const ProcessPath& path, const Joints& home,
                                               double step_m,
                                               const std::vector<double>& candidates);

struct ProcessPlanOptions {
  /// The planner for the leg from home and for any path leg whose straight motion collides.
  PlannerOptions planner;
  /// Largest distance between two path samples (m).
  double sample_step_m = 0.005;
  /// The torch's headings about the vertical along the path, tried in this order (e.g. from
  /// rankHeadings()): the first whose IK chain exists and whose every sample is free on the map
  /// is planned.
  std::vector<double> headings_rad{0.0};
};

/// What planning along a process path gave.
struct ProcessPlan {
  bool solved = false;
  std::string failure;         ///< why not, when not solved
  std::vector<Joints> path;    ///< home ... the last path pose, states at most a joint step apart
  std::size_t path_start = 0;  ///< index in `path` of the first path pose
  double seconds = 0.0;        ///< all planning, IK and straight-leg checks included
  long checks = 0;             ///< state checks made
  int planned_legs = 0;        ///< legs that needed the planner (the home leg included)
  double home_leg_s = 0.0;     ///< the planner's time on the home leg
  double heading_rad = 0.0;    ///< the torch heading planned
};

/// Plans home -> first path pose -> ... -> last path pose. Path legs: the straight joint motion
/// between consecutive samples' IK solutions, checked every joint step; where it collides, the
/// planner between them, its states' TCP kept within the segment's tolerance of the segment
/// (else the plan fails). Every state of the result was checked by `valid`.
[[nodiscard]] ProcessPlan planProcessPath(const robot::RobotModel& robot,
                                          const RobotStateChecker& checker, const Joints& home,
                                          const ProcessPath& path,
                                          const ProcessPlanOptions& options);

/// The dense re-check of a path on another map (the full-resolution one): the path densified so
/// that no robot point moves more than `step_m` between neighbours, every state checked.
struct Recheck {
  bool free = true;
  std::size_t states = 0;     ///< states checked
  std::size_t colliding = 0;  ///< of them colliding
  double tcp_length_m = 0.0;  ///< the TCP's path length along the densified path
};
[[nodiscard]] Recheck recheck(const robot::RobotModel& robot, const RobotStateChecker& checker,
                              const std::vector<Joints>& path, double step_m);

}  // namespace cellmap::planning
