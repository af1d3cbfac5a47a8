#pragma once
/// `cellmap check MAP --robot ROBOT.yaml (--joints ... | --states FILE | --path PATH.yaml)`: robot
/// states, or a process path's tool poses (with IK), checked against a map
/// (stages/check/state_check.hpp, path_check.hpp).
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "pipeline/core/error.hpp"
#include "stages/robot/robot_model.hpp"

namespace cellmap::cli {

/// Joint values as the command line takes them ("0, 90 deg,-1.2 rad" or "0 90 -45": degrees, or
/// each with a unit), as many as the robot has joints. Throws ConfigError at `where`.
[[nodiscard]] robot::JointVector joints(const std::string& text, const robot::RobotModel& robot,
                                        const Location& where);

/// The `check` subcommand: its options live here until run().
class CheckCommand {
 public:
  /// Adds the subcommand and its options to `app`.
  explicit CheckCommand(CLI::App& app);
  ~CheckCommand();
  CheckCommand(const CheckCommand&) = delete;
  CheckCommand& operator=(const CheckCommand&) = delete;

  /// True if the command line chose `check`.
  [[nodiscard]] bool chosen() const;
  /// The exit code: 0 every state free (and every path pose reachable, without joint jumps),
  /// 1 something collides, is unreachable or jumps, 2 bad input (the error is logged).
  [[nodiscard]] int run() const;

 private:
  struct Args;
  CLI::App* sub_ = nullptr;
  std::unique_ptr<Args> args_;
};

}  // namespace cellmap::cli
