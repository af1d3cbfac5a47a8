#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "pipeline/core/error.hpp"
#include "stages/planning/joint_planner.hpp"

namespace cellmap::planning {
namespace {

/// A point in the unit square; a wall at x in [0.45, 0.55] with a gap at y in [0.8, 0.9] (or
/// none), so the straight line from left to right is blocked.
struct Wall {
  bool gap = true;
  bool operator()(const Joints& q) const {
    const bool in_wall = q[0] >= 0.45 && q[0] <= 0.55;
    const bool in_gap = gap && q[1] >= 0.8 && q[1] <= 0.9;
    return !in_wall || in_gap;
  }
};

JointLimits unitSquare() { return {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 1.0)}; }

/// The shortest way from (0.1, 0.1) to (0.9, 0.1) touches the gap's lower corners (0.45, 0.8)
/// and (0.55, 0.8). Paths checked every 0.01 may cut a corner by a little less than that.
const double kShortest = 2.0 * std::hypot(0.35, 0.7) + 0.1;
constexpr double kCornerCut = 0.01;

/// Every state of the path is valid and neighbours are at most `step` apart.
void expectValidPath(const PlanResult& r, const Joints& start, const Joints& goal, double step) {
  ASSERT_TRUE(r.solved);
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_TRUE(r.path.front().isApprox(start));
  EXPECT_TRUE(r.path.back().isApprox(goal));
  for (std::size_t i = 0; i < r.path.size(); ++i) {
    EXPECT_TRUE(Wall{}(r.path[i])) << "state " << i << " is in the wall";
    if (i > 0) {
      EXPECT_LE((r.path[i] - r.path[i - 1]).norm(), step + 1e-9) << "segment " << i;
    }
  }
  EXPECT_NEAR(r.length, pathLength(r.path), 1e-12);
  EXPECT_GT(r.checks, 0);
}

TEST(JointPlanner, BothPlannersGoThroughTheGap) {
  const Joints start = Eigen::Vector2d(0.1, 0.1), goal = Eigen::Vector2d(0.9, 0.1);
  for (const std::string name : {"rrt_connect", "rrt_star"}) {
    PlannerOptions options;
    options.planner = name;
    options.time_limit_s = name == "rrt_star" ? 1.0 : 5.0;
    const PlanResult r = plan(unitSquare(), start, goal, Wall{}, options);
    SCOPED_TRACE(name);
    expectValidPath(r, start, goal, options.joint_step_rad);
    EXPECT_GE(r.length, kShortest - kCornerCut);
    const bool through_gap = std::any_of(r.path.begin(), r.path.end(), [](const Joints& q) {
      return std::abs(q[0] - 0.5) < 0.05 && q[1] >= 0.8 && q[1] <= 0.9;
    });
    EXPECT_TRUE(through_gap);
  }
}

TEST(JointPlanner, RrtStarPathIsNearTheShortest) {
  const Joints start = Eigen::Vector2d(0.1, 0.1), goal = Eigen::Vector2d(0.9, 0.1);
  PlannerOptions options;
  options.planner = "rrt_star";
  options.time_limit_s = 2.0;
  const PlanResult r = plan(unitSquare(), start, goal, Wall{}, options);
  ASSERT_TRUE(r.solved);
  EXPECT_GE(r.length, kShortest - kCornerCut);
  EXPECT_LE(r.length, 1.15 * kShortest);
}

TEST(JointPlanner, NoWayThroughIsNotSolved) {
  PlannerOptions options;
  options.time_limit_s = 0.3;
  const PlanResult r = plan(unitSquare(), Eigen::Vector2d(0.1, 0.1), Eigen::Vector2d(0.9, 0.1),
                            Wall{false}, options);
  EXPECT_FALSE(r.solved);
  EXPECT_TRUE(r.path.empty());
}

TEST(JointPlanner, BadRequestsAreNamed) {
  const auto message = [](const auto& call) -> std::string {
    try {
      call();
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  const Joints ok = Eigen::Vector2d(0.1, 0.1);
  EXPECT_NE(message([&] {
              (void)plan(unitSquare(), Eigen::Vector2d(0.5, 0.5), ok, Wall{});
            }).find("start (0.5"),
            std::string::npos);
  EXPECT_NE(message([&] {
              (void)plan(unitSquare(), ok, Eigen::Vector2d(1.5, 0.5), Wall{});
            }).find("goal (1.5"),
            std::string::npos);
  EXPECT_NE(message([&] {
              (void)plan(unitSquare(), ok, Eigen::Vector3d(0.2, 0.2, 0.2), Wall{});
            }).find("3 joints"),
            std::string::npos);
  PlannerOptions options;
  options.planner = "prm";
  try {
    (void)plan(unitSquare(), ok, Eigen::Vector2d(0.2, 0.2), Wall{}, options);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.where().key, "planner");
  }
}

TEST(JointPlanner, DensifyMeetsTheStepOfTheGivenMotion) {
  // The motion of a 1 m arm's tip: chord length of the angle change of joint 1.
  const auto tip = [](const Joints& a, const Joints& b) {
    return 2.0 * std::abs(std::sin(0.5 * (b[0] - a[0])));
  };
  const std::vector<Joints> path{Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 0.3),
                                 Eigen::Vector2d(1.0, 0.5)};
  const std::vector<Joints> dense = densify(path, 0.001, tip);
  ASSERT_GT(dense.size(), 1000u);
  EXPECT_TRUE(dense.front().isApprox(path.front()));
  EXPECT_TRUE(dense.back().isApprox(path.back()));
  for (std::size_t i = 1; i < dense.size(); ++i) EXPECT_LE(tip(dense[i - 1], dense[i]), 0.001);
  EXPECT_THROW((void)densify(path, 0.0, tip), InputError);
}

}  // namespace
}  // namespace cellmap::planning
