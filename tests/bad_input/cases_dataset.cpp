// A dataset folder's own files through `cellmap run` (profiles.load): dataset.yaml, a pass's
// stamps.csv and poses.tum, one broken at a time in a tiny dataset the case writes. Each
// refusal names the file, its line or key, and what was expected.
#include <string>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/tiny_dataset_case.hpp"

namespace cellmap::test {
namespace {

const std::string kYaml = "ds/dataset.yaml";
const std::string kStamps = "ds/pass_0/stamps.csv";
const std::string kPoses = "ds/pass_0/poses.tum";

/// The tiny dataset's dataset.yaml with one piece of text replaced.
std::string yamlWith(const std::string& from, const std::string& to) {
  std::string yaml = tinyDatasetYaml();
  yaml.replace(yaml.find(from), from.size(), to);
  return yaml;
}

BadInput yamlCase(const std::string& name, const std::string& yaml,
                  std::vector<std::string> expect) {
  expect.insert(expect.begin(), kYaml);
  return tinyDatasetRun(name, {{kYaml, yaml}}, std::move(expect));
}

BadInput stampsCase(const std::string& name, const std::string& stamps,
                    std::vector<std::string> expect) {
  return tinyDatasetRun(name, {{kStamps, stamps}}, std::move(expect));
}

BadInput posesCase(const std::string& name, const std::string& poses,
                   std::vector<std::string> expect) {
  return tinyDatasetRun(name, {{kPoses, poses}}, std::move(expect));
}

}  // namespace

CELLMAP_BAD_INPUTS(dataset) {
  return {
      // dataset.yaml
      tinyDatasetRun("yaml_missing", {{kYaml, "<absent>"}}, {"ds", "no dataset.yaml"}),
      yamlCase("yaml_empty", "", {"expected a map"}),
      yamlCase("yaml_syntax_error", "format: cellmap-dataset/1\nsensor: [points_per_profile: 2\n",
               {}),
      yamlCase("yaml_not_a_map", "- format\n- sensor\n", {"expected a map"}),
      yamlCase("yaml_unknown_key", tinyDatasetYaml() + "colour: red\n", {"colour"}),
      yamlCase("yaml_format_unknown", yamlWith("cellmap-dataset/1", "cellmap-dataset/9"),
               {"format", "cellmap-dataset/9"}),
      yamlCase("yaml_no_sensor", yamlWith("sensor:\n  points_per_profile: 2\n  units: m\n", ""),
               {"sensor"}),
      yamlCase("yaml_points_per_profile_negative",
               yamlWith("points_per_profile: 2", "points_per_profile: -3"),
               {"points_per_profile", "> 0"}),
      yamlCase("yaml_points_per_profile_huge",
               yamlWith("points_per_profile: 2", "points_per_profile: 100000000000000000000000"),
               {"points_per_profile"}),
      yamlCase("yaml_points_per_profile_text",
               yamlWith("points_per_profile: 2", "points_per_profile: many"),
               {"points_per_profile"}),
      yamlCase("yaml_units_inch", yamlWith("units: m", "units: inch"), {"units", "m or mm"}),
      yamlCase("yaml_sensor_unknown_key", tinyDatasetYaml("  ranges: [1 m, 2 m]\n"), {"ranges"}),
      yamlCase("yaml_poses_frame_unknown", yamlWith("poses: sensor", "poses: tool"),
               {"poses", "flange or sensor"}),
      yamlCase("yaml_flange_without_hand_eye", yamlWith("poses: sensor", "poses: flange"),
               {"T_flange_sensor"}),
      yamlCase("yaml_hand_eye_zero_quaternion",
               yamlWith("poses: sensor",
                        "poses: flange\n  T_flange_sensor: {position: [0, 0, "
                        "0], orientation: [0, 0, 0, 0]}"),
               {"T_flange_sensor"}),
      yamlCase("yaml_hand_eye_nan",
               yamlWith("poses: sensor",
                        "poses: flange\n  T_flange_sensor: {position: [0, nan, "
                        "0], orientation: [0, 0, 0, 1]}"),
               {"T_flange_sensor"}),
      yamlCase("yaml_time_offset_text",
               yamlWith("poses: sensor", "poses: sensor\n  time_offset: soon"),
               {"time_offset", "soon"}),
      yamlCase("yaml_time_offset_inf",
               yamlWith("poses: sensor", "poses: sensor\n  time_offset: 1e999"), {"time_offset"}),
      yamlCase(
          "yaml_no_passes",
          yamlWith(tinyDatasetYaml().substr(tinyDatasetYaml().find("passes:")), "passes: []\n"),
          {"passes", "at least one pass"}),
      yamlCase("yaml_pass_file_missing", yamlWith("pass_0/stamps.csv", "pass_0/stamp.csv"),
               {"stamps", "does not exist"}),
      yamlCase("yaml_pass_name_a_path", yamlWith("name: pass_0", "name: ../up"),
               {"name", "folder name"}),
      yamlCase("yaml_pass_twice",
               tinyDatasetYaml() +
                   "  - {name: pass_0, profiles: pass_0/profiles.pcd, stamps: pass_0/stamps.csv, "
                   "poses: pass_0/poses.tum}\n",
               {"duplicate pass name"}),
      yamlCase("yaml_part_mesh_missing", tinyDatasetYaml() + "part:\n  mesh: part/part.stl\n",
               {"part", "does not exist"}),
      yamlCase("yaml_key_twice", tinyDatasetYaml() + "name: again\n", {"name"}),
      // stamps.csv
      stampsCase("stamps_empty", "", {kStamps, "empty file"}),
      stampsCase("stamps_header_wrong", "idx,t,enc\n0,0.1,0\n1,0.2,0\n",
                 {kStamps + ":1", "index,time,encoder"}),
      stampsCase("stamps_index_gap", "index,time,encoder\n0,0.1,0\n2,0.2,0\n",
                 {kStamps + ":3", "index 1"}),
      stampsCase("stamps_time_nan", "index,time,encoder\n0,0.1,0\n1,nan,0\n",
                 {kStamps + ":3", "finite time"}),
      stampsCase("stamps_time_backwards", "index,time,encoder\n0,0.2,0\n1,0.1,0\n",
                 {kStamps + ":3", "increase strictly"}),
      stampsCase("stamps_encoder_not_integer", "index,time,encoder\n0,0.1,0\n1,0.2,1.5\n",
                 {kStamps + ":3", "integer encoder"}),
      stampsCase("stamps_two_columns", "index,time,encoder\n0,0.1,0\n1,0.2\n",
                 {kStamps + ":3", "3 comma-separated"}),
      stampsCase("stamps_index_overflow",
                 "index,time,encoder\n0,0.1,0\n99999999999999999999999,0.2,0\n",
                 {kStamps + ":3", "index 1"}),
      stampsCase("stamps_more_rows_than_profiles",
                 "index,time,encoder\n0,0.1,0\n1,0.2,0\n2,0.3,0\n",
                 {kStamps, "3 profile rows", "2 profiles"}),
      // poses.tum
      posesCase("poses_empty", "", {kPoses, "no poses"}),
      posesCase("poses_seven_values", "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 1\n",
                {kPoses + ":2", "8 values"}),
      posesCase("poses_not_a_number", "0 0 0 0 0 0 0 1\n1 0 zero 0 0 0 0 1\n",
                {kPoses + ":2", "value 3", "zero"}),
      posesCase("poses_inf", "0 0 0 0 0 0 0 1\n1 0 0 inf 0 0 0 1\n", {kPoses + ":2", "value 4"}),
      posesCase("poses_zero_quaternion", "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 0\n",
                {kPoses + ":2", "zero"}),
      posesCase("poses_backwards", "1 0 0 0 0 0 0 1\n0 0 0 0 0 0 0 1\n",
                {kPoses + ":2", "increase strictly"}),
      posesCase("poses_do_not_cover_the_profiles", "0 0 0 0 0 0 0 1\n0.15 0 0 0 0 0 0 1\n",
                {kStamps + ":3", "profile 1", "never extrapolated"}),
  };
}

}  // namespace cellmap::test
