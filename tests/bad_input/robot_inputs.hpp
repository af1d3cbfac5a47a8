#pragma once
/// The small files of the robot, check, path and render cases (cases_robot.cpp, cases_check.cpp,
/// cases_path.cpp, cases_render.cpp): the shipped cellmap_arm (its URDF and ROBOT.yaml, which a
/// case may change), a good one-leaf map and a good world-frame path.
#include <map>
#include <string>

#include "tests/support/test_support.hpp"

namespace cellmap::test {

/// A good .bt: one occupied leaf at depth 16 (15 inner records with child 0, then the leaf).
inline std::string oneLeafBt() {
  std::string map = "# Octomap OcTree binary file\nid OcTree\nsize 17\nres 0.1\ndata\n";
  for (int i = 0; i < 15; ++i) map += std::string("\x03\x00", 2);
  map += std::string("\x01\x00", 2);
  return map;
}

/// The shipped cellmap_arm's arm.urdf.
inline std::string armUrdf() {
  return readFile(sourceDir() / "datasets" / "robots" / "cellmap_arm" / "arm.urdf");
}

/// The shipped cellmap_arm's robot.yaml.
inline std::string armYaml() {
  return readFile(sourceDir() / "datasets" / "robots" / "cellmap_arm" / "robot.yaml");
}

/// `text` with the first `from` replaced by `to` (the text unchanged if `from` is absent, which
/// the case's expectation then shows).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// A world-frame path of two waypoints 10 cm apart in front of the arm.
inline const char* const kGoodPath =
    "frame: world\nunits: m\nwaypoints:\n  - {position: [0.0, -0.3, 0.4]}\n"
    "  - {position: [0.1, -0.3, 0.4]}\n";

/// The files of a check or render run: arm.urdf, robot.yaml and map.bt, good unless given.
inline std::map<std::string, std::string> armFiles(const std::string& urdf = armUrdf(),
                                                   const std::string& yaml = armYaml()) {
  return {{"arm.urdf", urdf}, {"robot.yaml", yaml}, {"map.bt", oneLeafBt()}};
}

}  // namespace cellmap::test
