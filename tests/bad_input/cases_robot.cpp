// A robot as `cellmap check --robot` reads it (the same reader as `render --robot` and
// plan.check_path): the URDF, checked before liburdfdom parses it and every value after, each
// refusal against the URDF file with the link or joint (and its line); ROBOT.yaml's keys with
// their key paths. The map is good and read after the robot.
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/robot_inputs.hpp"

namespace cellmap::test {
namespace {

const std::string kCheck = "check map.bt --robot robot.yaml --joints 0,0,0,0,90,0";

/// arm.urdf with `from` replaced by `to`.
BadInput urdfCase(const std::string& name, const std::string& from, const std::string& to,
                  std::vector<std::string> expect) {
  expect.insert(expect.begin(), "arm.urdf");
  return {"urdf_" + name, armFiles(replaced(armUrdf(), from, to)), kCheck, std::move(expect)};
}

/// robot.yaml with `from` replaced by `to`.
BadInput yamlCase(const std::string& name, const std::string& from, const std::string& to,
                  std::vector<std::string> expect) {
  expect.insert(expect.begin(), "robot.yaml");
  return {"yaml_" + name, armFiles(armUrdf(), replaced(armYaml(), from, to)), kCheck,
          std::move(expect)};
}

const std::string kSphere = "<sphere radius=\"0.075\"/>";
const std::string kFoot = "<box size=\"0.5 0.5 0.2\"/>";
const std::string kTurntable = "<cylinder radius=\"0.23\" length=\"0.24\"/>";
const std::string kFootOrigin = "<origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/>";
const std::string kJoint1Limit =
    "<limit lower=\"-3.2288591161895095\" upper=\"3.2288591161895095\" effort=\"0\" "
    "velocity=\"2.72\"/>";
const std::string kJoint1Axis = "<axis xyz=\"0 0 1\"/>";
const std::string kJoint1Origin = "<origin xyz=\"0 0 0.2\" rpy=\"0 0 0\"/>";

}  // namespace

CELLMAP_BAD_INPUTS(robot) {
  return {
      // URDF: sizes, origins, joints (class 7: a sphere of radius -0.075 was checked against).
      urdfCase("sphere_radius_negative", kSphere, "<sphere radius=\"-0.075\"/>",
               {"link link_5", "radius", "-0.075"}),
      urdfCase("sphere_radius_zero", kSphere, "<sphere radius=\"0\"/>", {"link link_5", "radius"}),
      urdfCase("sphere_radius_nan", kSphere, "<sphere radius=\"nan\"/>", {"radius"}),
      urdfCase("sphere_radius_inf", kSphere, "<sphere radius=\"inf\"/>", {"radius"}),
      urdfCase("box_size_negative", kFoot, "<box size=\"0.5 -0.5 0.2\"/>",
               {"link base_link", "box"}),
      urdfCase("box_size_zero", kFoot, "<box size=\"0 0.5 0.2\"/>", {"link base_link", "box"}),
      urdfCase("cylinder_radius_zero", kTurntable, "<cylinder radius=\"0\" length=\"0.24\"/>",
               {"link link_1", "cylinder"}),
      urdfCase("cylinder_length_negative", kTurntable,
               "<cylinder radius=\"0.23\" length=\"-0.24\"/>", {"link link_1", "cylinder"}),
      urdfCase("collision_origin_nan", kFootOrigin, "<origin xyz=\"0 nan 0.1\" rpy=\"0 0 0\"/>",
               {"[nan]"}),
      urdfCase("collision_origin_inf", kFootOrigin, "<origin xyz=\"0 0 1e999\" rpy=\"0 0 0\"/>",
               {}),
      urdfCase("joint_limits_reversed", kJoint1Limit,
               "<limit lower=\"1\" upper=\"-1\" effort=\"0\" velocity=\"2.72\"/>",
               {"joint joint_1", "lower <= upper"}),
      urdfCase("joint_limit_nan", kJoint1Limit,
               "<limit lower=\"nan\" upper=\"1\" effort=\"0\" velocity=\"2.72\"/>", {"lower"}),
      urdfCase("joint_no_limit", kJoint1Limit, "", {"joint_1", "limits"}),
      urdfCase("joint_axis_zero", kJoint1Axis, "<axis xyz=\"0 0 0\"/>", {"joint_1", "axis"}),
      urdfCase("joint_axis_nan", kJoint1Axis, "<axis xyz=\"0 nan 1\"/>", {"axis"}),
      urdfCase("joint_origin_nan", kJoint1Origin, "<origin xyz=\"0 0 nan\" rpy=\"0 0 0\"/>",
               {"[nan]"}),
      urdfCase("joint_planar", "<joint name=\"joint_1\" type=\"revolute\">",
               "<joint name=\"joint_1\" type=\"planar\">", {"joint_1", "planar"}),
      urdfCase("joint_unknown_child", "<child link=\"link_1\"/>", "<child link=\"link_9\"/>",
               {"not a valid URDF"}),
      urdfCase("two_roots", "<link name=\"tool0\"/>",
               "<link name=\"tool0\"/>\n  <link name=\"stray\"/>", {"not a valid URDF"}),
      urdfCase("cycle", "<parent link=\"base_link\"/>", "<parent link=\"link_6\"/>",
               {"a cycle through link"}),
      urdfCase("link_its_own_parent", "<parent link=\"link_4\"/>", "<parent link=\"link_5\"/>",
               {"link link_5", "own parent"}),
      urdfCase("link_twice", "<link name=\"tool0\"/>",
               "<link name=\"tool0\"/>\n  <link name=\"link_1\"/>", {"not a valid URDF"}),
      urdfCase("mesh_missing", kSphere, "<mesh filename=\"gone.stl\"/>",
               {"link_5", "gone.stl", "does not exist"}),
      urdfCase("mesh_package_path", kSphere, "<mesh filename=\"package://arm/m.stl\"/>",
               {"package://"}),
      urdfCase("mesh_scale_zero", kSphere, "<mesh filename=\"m.stl\" scale=\"0 1 1\"/>",
               {"link link_5", "scale"}),
      urdfCase("not_xml", "<?xml", "this is not xml <?xml", {"not a valid URDF"}),
      urdfCase("no_robot_element", "<robot name=\"cellmap_arm\">", "<robot_x name=\"a\">",
               {"not a valid URDF"}),
      urdfCase("nul_byte", "<link name=\"link_6\">", std::string("<link name=\"link_6\">\0", 21),
               {"control character"}),
      urdfCase("control_character", "<link name=\"link_6\">", "<link name=\"link_6\">\x1b",
               {"control character"}),
      {"urdf_empty", armFiles(""), kCheck, {"arm.urdf", "not a valid URDF"}},
      {"urdf_missing",
       {{"robot.yaml", armYaml()}, {"map.bt", oneLeafBt()}},
       kCheck,
       {"arm.urdf", "does not exist"}},
      // ROBOT.yaml: every key with its path.
      yamlCase("unknown_key", "home:", "colour: red\nhome:", {"colour", "unknown key"}),
      yamlCase("tool_unknown_key", "  tcp:", "  colour: red\n  tcp:", {"tool.colour"}),
      yamlCase("tool_sphere_negative",
               "    - {type: box, size: [0.08, 0.08, 0.05], pose: {position: [0, 0, 0.025]}}",
               "    - {type: sphere, radius: -20 mm}", {"tool.shapes[0].radius", "> 0"}),
      yamlCase("tool_box_zero", "size: [0.08, 0.08, 0.05]", "size: [0.08, 0, 0.05]",
               {"tool.shapes[0].size", "> 0"}),
      yamlCase("tool_shape_type", "type: box", "type: cone", {"tool.shapes[0].type", "cone"}),
      yamlCase("tool_capsule_length_nan", "length: 210 mm", "length: nan",
               {"tool.shapes[1].length"}),
      yamlCase("tcp_zero_quaternion", "orientation: [0, 0.190809, 0, 0.981627]}",
               "orientation: [0, 0, 0, 0]}", {"tool.tcp.orientation", "zero"}),
      yamlCase("base_nan", "position: [0.0, -1.2, 0.0]", "position: [0.0, nan, 0.0]",
               {"base.position"}),
      // README "Units": lengths and angles carry units in ROBOT.yaml (a bare home meant rad).
      yamlCase("tool_radius_bare", "radius: 22 mm", "radius: 0.022",
               {"tool.shapes[1].radius", "0.022 has no unit: write 0.022 mm or 0.022 m"}),
      yamlCase("home_bare", "home: [0, 0, 0, 0, 90 deg, 0]", "home: [0, 0, 0, 0, 1.57, 0]",
               {"home[4]", "1.57 has no unit: write 1.57 deg or 1.57 rad"}),
      yamlCase("opw_length_bare", "a1: 260 mm", "a1: 0.26", {"kinematics.opw.a1", "no unit"}),
      yamlCase("home_count", "home: [0, 0, 0, 0, 90 deg, 0]", "home: [0, 0, 0]",
               {"home", "6 joint angles"}),
      yamlCase("home_outside_limits", "home: [0, 0, 0, 0, 90 deg, 0]",
               "home: [0, 0, 0, 0, 200 deg, 0]", {"home", "outside its limits"}),
      yamlCase("home_text", "home: [0, 0, 0, 0, 90 deg, 0]", "home: [0, 0, 0, 0, lots, 0]",
               {"home[4]", "angle"}),
      yamlCase("base_link_unknown",
               "home:", "base_link: floor\nhome:", {"base_link", "no link named 'floor'"}),
      yamlCase("tip_link_unknown", "home:", "tip_link: torch\nhome:", {"tip_link", "torch"}),
      yamlCase("ignore_unknown_link", "home:",
               "self_collision:\n  ignore: [[link_1, elbow]]\nhome:", {"self_collision", "elbow"}),
      yamlCase("opw_c2_negative", "c2: 680 mm", "c2: -680 mm", {"kinematics.opw.c2", "> 0"}),
      yamlCase("opw_disagrees", "a1: 260 mm", "a1: 300 mm", {"kinematics.opw", "disagree"}),
      yamlCase("opw_sign_two", "sign_corrections: [1, 1, 1, 1, 1, 1]",
               "sign_corrections: [1, 2, 1, 1, 1, 1]", {"sign_corrections", "1 or -1"}),
      yamlCase("tool_mesh_missing",
               "  tcp:", "  mesh: torch.stl\n  tcp:", {"tool.mesh", "torch.stl", "does not exist"}),
      yamlCase("complex_key", "home:", "? [a, b]\n: 1\nhome:", {"a key must be a plain name"}),
      yamlCase("flow_complex_key", "home:", "{[a]: 1}: 2\nhome:", {"a key must be a plain name"}),
      yamlCase("nul_byte", "home:", std::string("\0home:", 6), {"control character", "NUL"}),
      yamlCase("deep_nesting", "home: [0, 0, 0, 0, 90 deg, 0]",
               "home: " + std::string(200, '[') + std::string(200, ']'), {"nest deeper than 64"}),
      yamlCase("key_twice", "home:", "urdf: arm.urdf\nhome:", {"urdf", "appears twice"}),
      {"yaml_not_a_map",
       armFiles(armUrdf(), "- urdf\n- home\n"),
       kCheck,
       {"robot.yaml", "expected a map"}},
      {"yaml_missing",
       {{"arm.urdf", armUrdf()}, {"map.bt", oneLeafBt()}},
       kCheck,
       {"robot.yaml", "does not exist"}},
  };
}

}  // namespace cellmap::test
