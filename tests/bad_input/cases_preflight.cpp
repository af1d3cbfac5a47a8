// The plan's preflight: `cellmap run` stops before its first stage on every file dataset.yaml
// names that is missing (a pass's profiles, stamps, poses, cloud or trajectory, the part mesh, its
// nominal pose, the process path, the ground truth), on a stage that needs what the dataset lacks
// (profiles.path without a process path, localize.icp without a part, map.octomap on passes
// without origins), and on a pass name the dataset lacks. Each error names dataset.yaml's key (or
// the stage) and its line; nothing is written: no output folder, no report.failed.json.
#include <map>
#include <string>
#include <vector>

#include "tests/bad_input/catalogue.hpp"
#include "tests/bad_input/tiny_dataset_case.hpp"

namespace cellmap::test {
namespace {

/// The tiny dataset with `extra` appended to dataset.yaml and some files changed ("<absent>":
/// left out), run by a config of `stages` (after profiles.load, one YAML list entry a line).
BadInput preflightCase(std::string name, const std::string& extra,
                       const std::map<std::string, std::string>& changes, const std::string& stages,
                       std::vector<std::string> expect) {
  std::map<std::string, std::string> files = {
      {"ds/dataset.yaml", tinyDatasetYaml() + extra},
      {"ds/part.stl", "solid p\nendsolid p\n"},
      {"ds/nominal.yaml", "T_world_part: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}\n"},
      {"ds/path.yaml", "frame: world\nunits: m\nwaypoints: []\n"}};
  for (const auto& [file, bytes] : changes) files[file] = bytes;
  BadInput c = tinyDatasetRun(std::move(name), files, std::move(expect),
                              stages + "  - stage: map.octomap\n    resolution: 10 mm\n");
  c.may_write.clear();  // not even the output folder or a failed run's report may appear
  return c;
}

const std::string kCloudDataset =
    "format: cellmap-dataset/1\nsensor:\n  units: m\npasses:\n  - name: scan\n"
    "    cloud: scan.pcd\n";
const std::string kCloud =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0 0 0\n0.5 0.2 0.1\n";

}  // namespace

CELLMAP_BAD_INPUTS(preflight) {
  std::vector<BadInput> cases;
  for (const char* file : {"profiles.pcd", "stamps.csv", "poses.tum"}) {
    const std::string key = std::string(file).substr(0, std::string(file).find('.'));
    cases.push_back(preflightCase("pass_" + key + "_missing", "",
                                  {{"ds/pass_0/" + std::string(file), "<absent>"}}, "",
                                  {"passes[0]." + key, "file does not exist",
                                   "ds/pass_0/" + std::string(file), "dataset.yaml:"}));
  }
  const std::vector<BadInput> more = {
      preflightCase("part_mesh_missing", "part:\n  mesh: part.stl\n", {{"ds/part.stl", "<absent>"}},
                    "", {"part.mesh", "file does not exist", "ds/part.stl", "dataset.yaml:14"}),
      preflightCase("nominal_pose_missing",
                    "part:\n  mesh: part.stl\n  nominal_pose: nominal.yaml\n",
                    {{"ds/nominal.yaml", "<absent>"}}, "",
                    {"part.nominal_pose", "file does not exist", "dataset.yaml:15"}),
      preflightCase("process_path_missing", "process_path: path.yaml\n",
                    {{"ds/path.yaml", "<absent>"}}, "",
                    {"process_path", "file does not exist", "ds/path.yaml", "dataset.yaml:13"}),
      preflightCase("ground_truth_missing", "ground_truth: truth.yaml\n", {}, "",
                    {"ground_truth", "file does not exist", "truth.yaml", "dataset.yaml:13"}),
      preflightCase("process_path_folder", "process_path: pass_0\n", {}, "",
                    {"process_path", "is not a regular file", "dataset.yaml:13"}),
      preflightCase("cloud_missing", "",
                    {{"ds/dataset.yaml", kCloudDataset + "    origins: none\n"}}, "",
                    {"passes[0].cloud", "file does not exist", "scan.pcd", "dataset.yaml:6"}),
      preflightCase(
          "trajectory_missing", "",
          {{"ds/dataset.yaml", kCloudDataset + "    origins: trajectory\n    trajectory: t.tum\n"
                                               "    time_field: time\n"},
           {"ds/scan.pcd", kCloud}},
          "", {"passes[0].trajectory", "file does not exist", "t.tum", "dataset.yaml:8"}),
      // What a stage needs of the dataset.
      preflightCase("path_without_process_path", "", {}, "  - stage: profiles.path\n",
                    {"process_path", "names no process_path", "give profiles.path a file"}),
      preflightCase("localize_without_part", "", {},
                    "  - stage: localize.icp\n    transform_path: false\n",
                    {"part", "names no part mesh to localize"}),
      preflightCase("localize_without_nominal", "part:\n  mesh: part.stl\n", {},
                    "  - stage: localize.icp\n    transform_path: false\n",
                    {"part", "names no nominal part pose"}),
      preflightCase("pass_unknown", "",
                    {{"run.yaml",
                      "dataset: ds\nstages:\n  - stage: profiles.load\n"
                      "    passes: [pass_0, pass_9]\n"
                      "  - stage: map.octomap\n    resolution: 10 mm\n"}},
                    "", {"stages[0] (profiles.load).passes", "no pass 'pass_9'", "pass_0"}),
      preflightCase("no_dataset", "", {{"run.yaml", "stages:\n  - stage: profiles.load\n"}}, "",
                    {"stages[0] (profiles.load)", "names none", "--set dataset="}),
      // Origins: map.octomap (and map.endpoints' max_range) refused at plan time, before the load.
      preflightCase(
          "octomap_without_origins", "",
          {{"ds/dataset.yaml", kCloudDataset + "    origins: none\n"}, {"ds/scan.pcd", kCloud}}, "",
          {"stages[1] (map.octomap)", "run.yaml:4", "pass 'scan'", "no sensor origins",
           "map.endpoints"}),
      preflightCase("endpoints_max_range_without_origins", "",
                    {{"ds/dataset.yaml", kCloudDataset + "    origins: none\n"},
                     {"ds/scan.pcd", kCloud},
                     {"run.yaml",
                      "dataset: ds\nstages:\n  - stage: profiles.load\n  - stage: map.endpoints\n"
                      "    resolution: 10 mm\n    max_range: 2 m\n"}},
                    "", {"stages[1] (map.endpoints)", "no sensor origins", "max_range"}),
  };
  cases.insert(cases.end(), more.begin(), more.end());
  return cases;
}

}  // namespace cellmap::test
