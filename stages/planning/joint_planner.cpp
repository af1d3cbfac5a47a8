#include "stages/planning/joint_planner.hpp"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "pipeline/core/error.hpp"

namespace cellmap::planning {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

std::string str(const Joints& q) {
  std::string out = "(";
  for (Eigen::Index i = 0; i < q.size(); ++i) out += (i ? ", " : "") + std::to_string(q[i]);
  return out + ")";
}

void checkState(const JointLimits& limits, const Joints& q, const std::string& name,
                const StateCheck& valid) {
  if (q.size() != limits.lower.size())
    throw InputError("the " + name + " has " + std::to_string(q.size()) + " joints, the limits " +
                     std::to_string(limits.lower.size()));
  for (Eigen::Index i = 0; i < q.size(); ++i)
    if (!(std::isfinite(q[i]) && q[i] >= limits.lower[i] && q[i] <= limits.upper[i]))
      throw InputError("the " + name + " " + str(q) + " is outside the joint limits (joint " +
                       std::to_string(i + 1) + ": " + std::to_string(limits.lower[i]) + " to " +
                       std::to_string(limits.upper[i]) + ")");
  if (!valid(q)) throw InputError("the " + name + " " + str(q) + " is itself in collision");
}

Joints toJoints(const ob::State* state, std::size_t n) {
  const auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
  Joints q(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) q[static_cast<Eigen::Index>(i)] = values[i];
  return q;
}

}  // namespace

void PlannerOptions::validate() const {
  if (planner != "rrt_connect" && planner != "rrt_star")
    throw ConfigError("must be rrt_connect or rrt_star, got " + planner,
                      Location{"", std::nullopt, "planner"});
  if (!(std::isfinite(time_limit_s) && time_limit_s > 0.0))
    throw ConfigError("must be a time > 0 s, got " + std::to_string(time_limit_s),
                      Location{"", std::nullopt, "time_limit"});
  if (!(std::isfinite(joint_step_rad) && joint_step_rad > 0.0))
    throw ConfigError("must be an angle > 0, got " + std::to_string(joint_step_rad),
                      Location{"", std::nullopt, "joint_step"});
}

double pathLength(const std::vector<Joints>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

PlanResult plan(const JointLimits& limits, const Joints& start, const Joints& goal,
                const StateCheck& valid, const PlannerOptions& options) {
  options.validate();
  const auto n = static_cast<std::size_t>(limits.lower.size());
  if (n == 0 || limits.upper.size() != limits.lower.size())
    throw InputError("the joint limits need one lower and one upper bound per joint");
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    if (!(std::isfinite(limits.lower[k]) && std::isfinite(limits.upper[k]) &&
          limits.lower[k] < limits.upper[k]))
      throw InputError("joint " + std::to_string(i + 1) +
                       "'s limits are not finite with lower < upper");
  }
  std::atomic<long> checks{0};
  const StateCheck counted = [&](const Joints& q) {
    ++checks;
    return valid(q);
  };
  checkState(limits, start, "start", counted);
  checkState(limits, goal, "goal", counted);

  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(n));
  ob::RealVectorBounds bounds(static_cast<unsigned>(n));
  for (std::size_t i = 0; i < n; ++i) {
    bounds.setLow(static_cast<unsigned>(i), limits.lower[static_cast<Eigen::Index>(i)]);
    bounds.setHigh(static_cast<unsigned>(i), limits.upper[static_cast<Eigen::Index>(i)]);
  }
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(
      [&counted, n](const ob::State* state) { return counted(toJoints(state, n)); });
  // OMPL's motion step is a fraction of the space's extent (Euclidean here); a Euclidean step of
  // joint_step_rad bounds every joint's step by it.
  si->setStateValidityCheckingResolution(options.joint_step_rad / space->getMaximumExtent());
  si->setup();

  ob::ScopedState<> from(space), to(space);
  for (std::size_t i = 0; i < n; ++i) {
    from[static_cast<unsigned>(i)] = start[static_cast<Eigen::Index>(i)];
    to[static_cast<unsigned>(i)] = goal[static_cast<Eigen::Index>(i)];
  }
  auto problem = std::make_shared<ob::ProblemDefinition>(si);
  problem->setStartAndGoalStates(from, to);

  ob::PlannerPtr planner;
  if (options.planner == "rrt_star")
    planner = std::make_shared<og::RRTstar>(si);
  else
    planner = std::make_shared<og::RRTConnect>(si);
  planner->setProblemDefinition(problem);
  planner->setup();

  PlanResult result;
  const auto t0 = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = planner->solve(options.time_limit_s);
  if (status == ob::PlannerStatus::EXACT_SOLUTION) {
    auto& path = *problem->getSolutionPath()->as<og::PathGeometric>();
    if (options.simplify) og::PathSimplifier(si).simplifyMax(path);
    if (options.interpolate) path.interpolate();
    result.solved = true;
    for (const ob::State* state : path.getStates()) result.path.push_back(toJoints(state, n));
    result.length = pathLength(result.path);
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.checks = checks.load();
  return result;
}

std::vector<Joints> densify(const std::vector<Joints>& path, double max_step,
                            const std::function<double(const Joints&, const Joints&)>& motion) {
  if (!(std::isfinite(max_step) && max_step > 0.0))
    throw InputError("the densify step must be > 0, got " + std::to_string(max_step));
  std::vector<Joints> out;
  if (path.empty()) return out;
  out.push_back(path.front());
  constexpr int kMaxPieces = 1 << 20;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Joints& a = path[i - 1];
    const Joints& b = path[i];
    int pieces = 1;
    // Doubling until every piece is short enough: a piece's motion is checked, not assumed.
    while (true) {
      bool short_enough = true;
      for (int k = 0; k < pieces && short_enough; ++k)
        short_enough = motion(a + (b - a) * (static_cast<double>(k) / pieces),
                              a + (b - a) * (static_cast<double>(k + 1) / pieces)) <= max_step;
      if (short_enough) break;
      pieces *= 2;
      if (pieces > kMaxPieces)
        throw InputError("a path segment needs more than 2^20 pieces of " +
                         std::to_string(max_step) + " each");
    }
    for (int k = 1; k <= pieces; ++k)
      out.push_back(a + (b - a) * (static_cast<double>(k) / pieces));
  }
  return out;
}

}  // namespace cellmap::planning
