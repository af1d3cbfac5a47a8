// `cellmap render` options that size its work (the voxels of a scan, the robot poses along a
// path) and the part pose file of `render --pose` and `localize --initial/--nominal`
// (readPartPose): refused before anything is drawn, naming the option or the file and key.
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/mesh_inputs.hpp"
#include "tests/bad_input/robot_inputs.hpp"

namespace cellmap::test {
namespace {

using mesh_inputs::kPose;
using mesh_inputs::scanPly;

BadInput renderScan(const std::string& name, const std::string& options,
                    std::vector<std::string> expect) {
  return {"scan_" + name,
          {{"scan.ply", scanPly()}},
          "render scan.ply -o out.png " + options,
          std::move(expect)};
}

BadInput renderRobot(const std::string& name, const std::string& options,
                     std::vector<std::string> expect) {
  auto files = armFiles();
  files["path.yaml"] = kGoodPath;
  return {"robot_" + name, files, "render map.bt -o out.png --robot robot.yaml " + options,
          std::move(expect)};
}

/// A good scan and mesh beside the pose file under test, through `command` (which reads
/// pose.yaml), the error naming pose.yaml first.
BadInput poseCase(const std::string& name, const std::string& command, const std::string& pose,
                  std::vector<std::string> expect) {
  expect.insert(expect.begin(), "pose.yaml");
  return {name,
          {{"scan.ply", scanPly()}, {"part.stl", binaryStl(cubeTriangles())}, {"pose.yaml", pose}},
          command,
          std::move(expect)};
}

BadInput renderPose(const std::string& name, const std::string& pose,
                    std::vector<std::string> expect) {
  return poseCase("pose_" + name, "render scan.ply --model part.stl --pose pose.yaml -o out.png",
                  pose, std::move(expect));
}

BadInput localizePose(const std::string& name, const std::string& pose,
                      std::vector<std::string> expect) {
  return poseCase("localize_pose_" + name,
                  "localize scan.ply part.stl --initial pose.yaml -o found.yaml", pose,
                  std::move(expect));
}

}  // namespace

CELLMAP_BAD_INPUTS(render) {
  return {
      // --cloud-voxel (issue 13 class 6: 1e-12 was "no occupied voxel to draw").
      renderScan("cloud_voxel_1e_12", "--cloud-voxel 1e-12 m", {"--cloud-voxel", "1 um"}),
      renderScan("cloud_voxel_too_small_for_extent", "--cloud-voxel 1.2e-6 m",
                 {"--cloud-voxel", "too small for the cloud's extent", "scan.ply"}),
      renderScan("cloud_voxel_zero", "--cloud-voxel 0 mm", {"--cloud-voxel"}),
      renderScan("cloud_voxel_negative", "--cloud-voxel -2 mm", {"--cloud-voxel"}),
      renderScan("cloud_voxel_nan", "--cloud-voxel nan mm", {"--cloud-voxel"}),
      renderScan("cloud_voxel_1_km", "--cloud-voxel 1 km", {"--cloud-voxel", "100 m"}),
      renderScan("width_huge", "--width 1000000", {"width", "16384"}),
      renderScan("zoom_zero", "--zoom 0", {"zoom"}),
      // --robot and --robot-poses.
      renderRobot("poses_zero", "--path path.yaml --robot-poses 0", {"--robot-poses", "1 … 1000"}),
      renderRobot("poses_two_billion", "--path path.yaml --robot-poses 2000000000",
                  {"--robot-poses", "1 … 1000"}),
      renderRobot("no_joints_no_path", "", {"--robot", "--joints"}),
      renderRobot("joints_and_path", "--path path.yaml --joints 0,0,0,0,90,0",
                  {"--joints", "not both"}),
      renderRobot("joints_count", "--joints 0,0", {"--joints", "6 joint values"}),
      {"robot_joints_without_robot",
       {{"map.bt", oneLeafBt()}},
       "render map.bt -o out.png --joints 0,0,0,0,90,0",
       {"--joints", "needs --robot"}},
      // The part pose file.
      renderPose("unknown_key", std::string(kPose) + "colour: red\n", {"colour", "unknown key"}),
      renderPose("no_key", "pose: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n",
                 {"pose", "unknown key"}),
      renderPose("empty", "", {"T_world_part"}),
      renderPose("position_nan",
                 "T_world_part: {position: [0, nan, 0], orientation: [0, 0, 0, 1]}\n",
                 {"T_world_part.position[1]"}),
      renderPose("quaternion_zero",
                 "T_world_part: {position: [0, 0, 0], orientation: [0, 0, 0, 0]}\n",
                 {"T_world_part.orientation", "zero"}),
      renderPose("quaternion_three",
                 "T_world_part: {position: [0, 0, 0], orientation: [0, 0, 1]}\n",
                 {"T_world_part.orientation", "4 numbers"}),
      renderPose("extra_pose_key",
                 "T_world_part: {position: [0, 0, 0], orientation: [0, 0, 0, 1], scale: 2}\n",
                 {"T_world_part.scale"}),
      renderPose("complex_key", "? [T_world_part]\n: 1\n", {"pose.yaml:1", "plain name"}),
      renderPose("nul_byte", std::string(kPose) + std::string("\0", 1), {"NUL"}),
      localizePose("unknown_key", std::string(kPose) + "fitness: 1\n", {"fitness", "unknown key"}),
      localizePose("position_inf",
                   "T_world_part: {position: [0, 0, 1e999], orientation: [0, 0, 0, 1]}\n",
                   {"T_world_part.position[2]"}),
      localizePose("deep", "T_world_part: " + std::string(80, '[') + std::string(80, ']') + "\n",
                   {"nest deeper than 64"}),
  };
}

}  // namespace cellmap::test
