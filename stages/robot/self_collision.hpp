#pragma once
/// Self-collision of a robot: its link pairs (RobotModel::collisionPairs) tested with FCL, every
/// shape grown by the self-contact tolerance first, so that touching links collide.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "stages/robot/robot_model.hpp"

namespace cellmap::robot {

/// Two links whose shapes come within this of each other collide. FCL's narrow phase (libccd's
/// GJK, tolerance 1e-6) calls touching shapes free and misses penetrations of up to about 0.3 um
/// (measured on the shipped and shared robots' shapes), so each shape is grown by this much before
/// FCL tests it: spheres and capsules by their radius, boxes on every side, convex hulls scaled
/// about their vertices' centroid until every face lies this much farther out (their far
/// vertices move farther: growthOf() says how far). Pairs at least 2 x the largest growth apart
/// are free.
inline constexpr double kSelfContactToleranceM = 1e-6;

/// The geometry grown by at least `margin_m` everywhere (see kSelfContactToleranceM).
[[nodiscard]] collision::Geometry grown(const collision::Geometry& geometry, double margin_m);

/// The largest distance a point of the geometry's surface moves when grown(): margin_m for a
/// sphere or capsule, sqrt(3) margin_m for a box, and for a hull its scale times the largest
/// distance of a vertex from the centroid.
[[nodiscard]] double growthOf(const collision::Geometry& geometry, double margin_m);

struct SelfCollision {
  std::vector<std::pair<std::string, std::string>> colliding;  ///< link names, in pair order
  std::size_t pairs_checked = 0;  ///< link pairs tested (stops early with first_only)
  [[nodiscard]] bool collides() const { return !colliding.empty(); }
};

/// Builds the FCL geometry of every link once; check() only moves it. The robot must outlive
/// the checker.
class SelfCollisionChecker {
 public:
  explicit SelfCollisionChecker(const RobotModel& robot);
  ~SelfCollisionChecker();
  SelfCollisionChecker(const SelfCollisionChecker&) = delete;
  SelfCollisionChecker& operator=(const SelfCollisionChecker&) = delete;

  /// The colliding link pairs at joint vector q (shapes touching or overlapping); with
  /// first_only, stops at the first.
  [[nodiscard]] SelfCollision check(const JointVector& q, bool first_only = false) const;

 private:
  struct Geometry;
  const RobotModel& robot_;
  std::vector<std::vector<Geometry>> link_geometry_;  ///< per link of the robot
};

}  // namespace cellmap::robot
