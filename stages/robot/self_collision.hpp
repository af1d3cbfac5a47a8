#pragma once
/// Self-collision of a robot: its link pairs (RobotModel::collisionPairs) tested with FCL.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "stages/robot/robot_model.hpp"

namespace cellmap::robot {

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
