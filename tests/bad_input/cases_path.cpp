// Process path files (pipeline/process_path_io) as `cellmap check --path` reads them (before
// the map: none.bt does not exist) and `cellmap render --path`: each refusal names the file, the
// line and the key. The YAML checks that every YAML file gets before yaml-cpp parses it
// (pipeline/yaml_io: size, control characters, nesting, complex keys, alias bombs) are here too.
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/robot_inputs.hpp"

namespace cellmap::test {
namespace {

BadInput checkPath(const std::string& name, const std::string& path,
                   std::vector<std::string> expect) {
  auto files = armFiles();
  files["path.yaml"] = path;
  expect.insert(expect.begin(), "path.yaml");
  return {"check_" + name, files, "check none.bt --robot robot.yaml --path path.yaml",
          std::move(expect)};
}

BadInput renderPath(const std::string& name, const std::string& path,
                    std::vector<std::string> expect) {
  expect.insert(expect.begin(), "path.yaml");
  return {"render_" + name,
          {{"map.bt", oneLeafBt()}, {"path.yaml", path}},
          "render map.bt --path path.yaml -o out.png",
          std::move(expect)};
}

std::string pathWith(const std::string& waypoint) {
  return "frame: world\nunits: m\nwaypoints:\n  - {position: [0, -0.3, 0.4]}\n  - " + waypoint +
         "\n";
}

/// Aliases that expand to 10^8 nodes from a file of a few hundred bytes.
std::string aliasBomb() {
  std::string yaml = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 8; ++i) {
    const std::string prev = "*a" + std::to_string(i - 1);
    yaml += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) yaml += (k ? ", " : "") + prev;
    yaml += "]\n";
  }
  return yaml + "frame: world\nunits: m\nwaypoints:\n  - {position: [0, 0, 0]}\n";
}

std::string manyWaypoints(std::size_t n) {
  std::string yaml = "frame: world\nunits: m\nwaypoints:\n";
  for (std::size_t i = 0; i < n; ++i) yaml += "- {position: [0, 0, 0]}\n";
  return yaml;
}

}  // namespace

CELLMAP_BAD_INPUTS(path) {
  return {
      checkPath("empty", "", {"map with frame"}),
      checkPath("not_a_map", "- frame\n- world\n", {"map with frame"}),
      checkPath("syntax_error", "frame: world\nunits: m\nwaypoints: [\n", {"not valid YAML"}),
      checkPath("no_frame", "waypoints:\n  - {position: [0, 0, 0]}\n", {"frame"}),
      checkPath("frame_unknown", "frame: tool\nwaypoints:\n  - {position: [0, 0, 0]}\n",
                {"frame", "part or world"}),
      checkPath("units_inch", "frame: world\nunits: inch\nwaypoints:\n  - {position: [0, 0, 0]}\n",
                {"units", "m or mm"}),
      checkPath("unknown_key", "frame: world\nspeed: 3\nwaypoints:\n  - {position: [0, 0, 0]}\n",
                {"speed", "unknown key"}),
      checkPath("no_waypoints", "frame: world\nunits: m\n", {"waypoints"}),
      checkPath("waypoints_empty", "frame: world\nunits: m\nwaypoints: []\n",
                {"waypoints", "non-empty"}),
      checkPath("waypoints_a_map", "frame: world\nunits: m\nwaypoints: {a: 1}\n", {"waypoints"}),
      checkPath("waypoint_unknown_key", pathWith("{position: [0, 0, 0], speed: 2}"),
                {"waypoints[1].speed"}),
      checkPath("position_two_numbers", pathWith("{position: [0, 0]}"),
                {"waypoints[1].position", "3 numbers"}),
      checkPath("position_nan", pathWith("{position: [0, .nan, 0]}"),
                {"waypoints[1].position[1]", "finite"}),
      checkPath("position_inf", pathWith("{position: [0, 0, 1e999]}"),
                {"waypoints[1].position[2]", "finite"}),
      checkPath("position_text", pathWith("{position: [0, here, 0]}"),
                {"waypoints[1].position[1]", "here"}),
      checkPath("no_position", pathWith("{orientation: [0, 0, 0, 1]}"),
                {"waypoints[1]", "position"}),
      checkPath("orientation_zero", pathWith("{position: [0, 0, 0], orientation: [0, 0, 0, 0]}"),
                {"waypoints[1].orientation", "zero length"}),
      checkPath("orientation_three", pathWith("{position: [0, 0, 0], orientation: [0, 0, 1]}"),
                {"waypoints[1].orientation", "4 numbers"}),
      checkPath("orientation_nan", pathWith("{position: [0, 0, 0], orientation: [0, nan, 0, 1]}"),
                {"waypoints[1].orientation[1]"}),
      checkPath("tolerance_negative", pathWith("{position: [0, 0, 0], tolerance: -1 mm}"),
                {"waypoints[1].tolerance", ">= 0"}),
      checkPath("tolerance_text", pathWith("{position: [0, 0, 0], tolerance: wide}"),
                {"waypoints[1].tolerance", "wide"}),
      checkPath("too_many_waypoints", manyWaypoints(100001), {"waypoints", "at most 100000"}),
      checkPath("key_twice",
                "frame: world\nframe: part\nunits: m\nwaypoints:\n  - {position: [0, 0, 0]}\n",
                {"frame", "appears twice"}),
      // The YAML checks of yaml_io, before yaml-cpp.
      checkPath("complex_key", "? [frame, x]\n: world\nwaypoints:\n  - {position: [0, 0, 0]}\n",
                {"path.yaml:1", "a key must be a plain name"}),
      checkPath("complex_key_in_waypoint", pathWith("{[position]: [0, 0, 0]}"),
                {"path.yaml:5", "a key must be a plain name"}),
      checkPath("nul_byte", std::string("frame: world\0\nwaypoints: []\n", 28),
                {"path.yaml:1", "NUL"}),
      checkPath("control_character",
                "frame: world\nunits: m\nwaypoints:\n  - {position: [0, 0, 0]}\x07\n",
                {"path.yaml:4", "control character"}),
      checkPath("escape_character", "frame: wor\x1bld\nwaypoints: []\n",
                {"path.yaml:1", "control character"}),
      checkPath("flow_nesting_deep",
                "frame: world\nunits: m\nwaypoints: " + std::string(10000, '[') +
                    std::string(10000, ']') + "\n",
                {"path.yaml:3", "nest deeper than 64"}),
      checkPath("block_nesting_deep",
                [] {
                  std::string yaml = "frame: world\nunits: m\nwaypoints:\n";
                  for (int i = 0; i < 100; ++i) yaml += std::string(i, ' ') + "- \n";
                  return yaml;
                }(),
                {"nest deeper than 64"}),
      checkPath("dash_nesting_deep",
                "frame: world\nunits: m\nwaypoints:\n" +
                    [] {
                      std::string line;
                      for (int i = 0; i < 100; ++i) line += "- ";
                      return line + "x\n";
                    }(),
                {"path.yaml:4", "nest deeper than 64"}),
      checkPath("alias_bomb", aliasBomb(), {"YAML nodes", "alias"}),
      checkPath("too_large", "frame: world\n#" + std::string(9u << 20, 'x') + "\n",
                {"bytes", "at most 8388608"}),
      // render --path reads the same file with the same reader.
      renderPath("position_nan", pathWith("{position: [0, .nan, 0]}"),
                 {"waypoints[1].position[1]"}),
      renderPath("complex_key", "? [a]\n: 1\n", {"a key must be a plain name"}),
      renderPath("nul_byte", std::string("frame: world\0", 13), {"NUL"}),
  };
}

}  // namespace cellmap::test
