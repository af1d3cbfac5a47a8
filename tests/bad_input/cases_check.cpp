// `cellmap check`: its options, states files and the order of its work. Every input but the map
// (the robot, the path, the states, the joints) is read and checked before the map is loaded,
// so most cases name a map that does not exist (none.bt) and must still be refused for what
// they are; bounded work (--step along a long path, --max-poses) is refused before any pose is
// made; the exit codes are README's (2), never CLI11's own.
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/robot_inputs.hpp"

namespace cellmap::test {
namespace {

/// `cellmap check none.bt --robot robot.yaml OPTIONS` with the arm and `files` added.
BadInput checkCase(const std::string& name, const std::string& options,
                   std::vector<std::string> expect,
                   const std::map<std::string, std::string>& files = {}) {
  auto all = armFiles();
  for (const auto& [file, bytes] : files) all[file] = bytes;
  return {name, all, "check none.bt --robot robot.yaml " + options, std::move(expect)};
}

BadInput pathCase(const std::string& name, const std::string& options,
                  std::vector<std::string> expect, const std::string& path = kGoodPath) {
  return checkCase(name, "--path path.yaml " + options, std::move(expect), {{"path.yaml", path}});
}

BadInput statesCase(const std::string& name, const std::string& states,
                    std::vector<std::string> expect, const std::string& options = "") {
  return checkCase(name, "--states states.txt " + options, std::move(expect),
                   {{"states.txt", states}});
}

const std::string kLongPath =
    "frame: world\nunits: m\nwaypoints:\n  - {position: [0, 0, 0]}\n  - {position: [1000000, 0, "
    "0]}\n";

}  // namespace

CELLMAP_BAD_INPUTS(check) {
  return {
      // Usage: README's exit code 2, one error line.
      checkCase("no_mode", "", {"exactly one of --joints, --states, --path"}),
      checkCase("joints_and_states", "--joints 0,0,0,0,0,0 --states s.txt", {"excludes"}),
      checkCase("unknown_option", "--joints 0,0,0,0,0,0 --colour red", {"--colour"}),
      {"no_robot", armFiles(), "check map.bt --joints 0,0,0,0,0,0", {"--robot"}},
      {"no_map", armFiles(), "check --robot robot.yaml --joints 0,0,0,0,0,0", {"MAP"}},
      {"step_without_value",
       armFiles(),
       "check map.bt --robot robot.yaml --path p.yaml --step",
       {"--step"}},
      {"max_poses_text",
       armFiles(),
       "check map.bt --robot robot.yaml --joints 0 --max-poses x",
       {"--max-poses"}},
      // Options of --path are refused without it.
      checkCase("step_with_joints", "--joints 0,0,0,0,90,0 --step 2mm", {"--step", "--path"}),
      checkCase("heading_with_states", "--states s.txt --heading 10", {"--heading", "--path"}),
      checkCase("home_with_joints", "--joints 0,0,0,0,90,0 --home 0,0,0,0,0,0", {"--home"}),
      checkCase("tool_orientation_with_joints", "--joints 0,0,0,0,90,0 --tool-orientation 180,0,0",
                {"--tool-orientation"}),
      // --joints
      checkCase("joints_count", "--joints 0,0,0", {"--joints", "6 joint values"}),
      checkCase("joints_text", "--joints 0,a,0,0,0,0", {"--joints", "joint 2", "'a'"}),
      checkCase("joints_nan", "--joints nan,0,0,0,0,0", {"--joints", "joint 1"}),
      checkCase("joints_inf", "--joints 0,0,inf,0,0,0", {"--joints", "joint 3"}),
      checkCase("joints_unit", "--joints 0,0,0,0,0,1kg", {"--joints", "joint 6"}),
      // --path options, before the map
      pathCase("step_zero", "--step 0", {"--step", "> 0"}),
      pathCase("step_bare", "--step 2", {"--step", "2 has no unit: write 2 mm or 2 m"}),
      pathCase("path_without_units", "", {"path.yaml", "add units: m or units: mm"},
               "frame: world\nwaypoints:\n  - {position: [0, 1.5, 0.4]}\n"),
      pathCase("step_negative", "--step -1mm", {"--step", "> 0"}),
      pathCase("step_nan", "--step nan", {"--step"}),
      pathCase("step_inf", "--step inf", {"--step"}),
      pathCase("step_text", "--step fine", {"--step", "fine"}),
      pathCase("step_tiny", "--step 1e-9mm", {"--step", "--max-poses", "tool poses"}),
      pathCase("segment_1e6_m", "", {"path.yaml", "--step", "--max-poses", "1e+09 tool poses"},
               kLongPath),
      pathCase("max_poses_exceeded", "--max-poses 10", {"--max-poses", "limit of 10"}),
      pathCase("max_poses_zero", "--max-poses 0", {"--max-poses", "at least 1"}),
      pathCase("heading_text", "--heading north", {"--heading", "north"}),
      pathCase("tilt_nan", "--tilt nan", {"--tilt"}),
      pathCase("max_jump_zero", "--max-jump 0", {"--max-jump", "> 0"}),
      pathCase("max_jump_negative", "--max-jump -5", {"--max-jump", "> 0"}),
      pathCase("tool_orientation_zero", "--tool-orientation 0,0,0,0",
               {"--tool-orientation", "zero"}),
      pathCase("tool_orientation_two_values", "--tool-orientation 0,1",
               {"--tool-orientation", "2 values"}),
      pathCase("tool_orientation_with_heading", "--tool-orientation 180,0,0 --heading 10",
               {"--tool-orientation", "replaces --heading"}),
      pathCase("home_count", "--home 0,0", {"--home", "6 joint values"}),
      pathCase("home_text", "--home 0,0,0,0,x,0", {"--home", "joint 5"}),
      pathCase("part_frame", "", {"path.yaml", "frame", "part frame"},
               "frame: part\nunits: m\nwaypoints:\n  - {position: [0, 0, 0]}\n"),
      checkCase("path_missing", "--path gone.yaml", {"gone.yaml", "does not exist"}),
      // --states, before the map
      statesCase("states_empty", "", {"states.txt", "no joint vector"}),
      statesCase("states_only_comments", "# nothing\n\n", {"states.txt", "no joint vector"}),
      statesCase("states_count", "0,0,0,0,0,0\n0,0,0\n", {"states.txt:2", "6 joint values"}),
      statesCase("states_nan", "nan 0 0 0 0 0\n", {"states.txt:1", "joint 1"}),
      statesCase("states_text", "0 0 0 0 0 0\n0 0 zero 0 0 0\n", {"states.txt:2", "joint 3"}),
      statesCase("states_nul", std::string("0 0 0\0 0 0 0\n", 13),
                 {"states.txt:1", "control character"}),
      statesCase("states_too_many", "0 0 0 0 0 0\n0 0 0 0 0 0\n0 0 0 0 0 0\n",
                 {"states.txt:3", "more than 2 states", "--max-poses"}, "--max-poses 2"),
      checkCase("states_missing", "--states gone.txt", {"gone.txt", "does not exist"}),
      checkCase("states_a_folder", "--states .", {"not a regular file"}),
      // The map, last: named when it is what is wrong.
      {"map_missing",
       armFiles(),
       "check none.bt --robot robot.yaml --joints 0,0,0,0,90,0",
       {"none.bt"}},
      {"map_not_an_octree",
       {{"arm.urdf", armUrdf()}, {"robot.yaml", armYaml()}, {"map.bt", "hello\n"}},
       "check map.bt --robot robot.yaml --joints 0,0,0,0,90,0",
       {"map.bt"}},
  };
}

}  // namespace cellmap::test
