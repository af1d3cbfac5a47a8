// What a state check computes: `cellmap check --query` and plan.check_path's `query` key. A value
// that names no part, an empty one, a stray comma, and --fcl without the map collision it
// cross-checks are refused before the map is read (none.bt does not exist), naming the option or
// the stage's key.
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/robot_inputs.hpp"
#include "tests/bad_input/tiny_dataset_case.hpp"

namespace cellmap::test {
namespace {

/// `cellmap check none.bt --robot robot.yaml --joints ... OPTIONS` with the arm.
BadInput queryCase(const std::string& name, const std::string& options,
                   std::vector<std::string> expect) {
  return {name, armFiles(), "check none.bt --robot robot.yaml --joints 0,0,0,0,90,0 " + options,
          std::move(expect)};
}

/// The tiny run with plan.check_path (the arm) given `query`: refused when the config is read.
BadInput stageCase(const std::string& name, const std::string& query,
                   std::vector<std::string> expect) {
  std::map<std::string, std::string> files = armFiles();
  files["run.yaml"] =
      "dataset: ds\nstages:\n  - stage: profiles.load\n  - stage: plan.check_path\n"
      "    robot: robot.yaml\n    query: " +
      query + "\n";
  return tinyDatasetRun(name, files, std::move(expect));
}

}  // namespace

CELLMAP_BAD_INPUTS(check_query) {
  return {
      queryCase("unknown_part", "--query collisions", {"--query", "'collisions'", "clearance"}),
      queryCase("empty", "--query ''", {"--query", "empty"}),
      queryCase("stray_comma", "--query collision,", {"--query", "'collision,'"}),
      queryCase("space_list", "--query 'collision self'", {"--query", "'collision self'"}),
      queryCase("upper_case", "--query ALL", {"--query", "'ALL'"}),
      queryCase("no_value", "--query", {"--query"}),
      queryCase("fcl_without_collision", "--query self,clearance --fcl",
                {"--fcl", "add collision to --query"}),
      stageCase("stage_unknown_part", "distance", {"plan.check_path", "query", "'distance'"}),
      stageCase("stage_empty", "''", {"plan.check_path", "query", "empty"}),
  };
}

}  // namespace cellmap::test
