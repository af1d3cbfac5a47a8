// `cellmap run` of the shipped configs as a user runs it: config/default.yaml ends with the
// verdict "pass" (the shipped arm follows case 1 on its Multimap, exit 0); the paper's exact
// experiment, config/paper_case1.yaml, keeps the recording's stray returns and ends with
// "fail" (exit 5): the torch hits voxels that stray returns made occupied.
// `cellmap check --path` on the run's own world path samples the same poses as plan.check_path.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>

#include "pipeline/yaml_io.hpp"
#include "tests/support/cli_run.hpp"
#include "tests/support/doc_numbers.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

std::string lastLine(const std::string& out) {
  auto end = out.find_last_not_of('\n');
  if (end == std::string::npos) return "";
  const auto start = out.rfind('\n', end);
  return out.substr(start == std::string::npos ? 0 : start + 1,
                    end - (start == std::string::npos ? 0 : start + 1) + 1);
}

nlohmann::json readJson(const fs::path& file) {
  return nlohmann::json::parse(test::readFile(file));
}

TEST(RunCli, DefaultConfigPassesItsPathCheck) {
  const test::TempDir dir;
  const fs::path out = dir.path() / "default";
  const auto run = test::cellmapCli("run " + (test::sourceDir() / "config/default.yaml").string() +
                                    " -o " + out.string());
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_THAT(lastLine(run.out), HasSubstr("verdict: pass (stages[11] (plan.check_path): the "
                                           "path is feasible for cellmap_arm on the Multimap: 341 "
                                           "tool poses reachable and free"));
  const auto report = readJson(out / "report.json");
  EXPECT_EQ(report["verdict"], "pass");
  const auto check = readJson(out / "path_check.json");
  EXPECT_EQ(check["poses"], 341);
  EXPECT_EQ(check["colliding"], 0);
  EXPECT_EQ(check["unreachable"], 0);
  // Not by a hair: the torch clears the Multimap's voxels by 19.4 mm (README, config/README.md).
  EXPECT_GT(check["min_clearance_m"].get<double>(), 0.01);
  std::cout << "default run: 341 poses free, clearance " << check["min_clearance_m"] << " m\n";
  const test::Doc configs("config/README.md");
  const double clearance_mm = check["min_clearance_m"].get<double>() * 1e3;
  configs.expect("What the default run reports .* case 1, ([0-9]+) tool poses, all reachable",
                 check["poses"]);
  configs.expect("no joint jump \\(max ([0-9.]+) deg between poses\\)",
                 check["max_joint_jump_deg"]);
  configs.expect("([0-9.]+) mm clearance to Multimap 1: verdict `pass`", clearance_mm);
  configs.expect("the same Multimap parameters leave the torch ([0-9.]+) mm clear", clearance_mm);

  // Every count the README states about this run is this run's (no drift).
  const test::Doc readme("README.md");
  const auto stage = [&](const std::string& name) {
    for (const auto& st : report["stages"])
      if (st["name"] == name) return st["stats"];
    ADD_FAILURE() << "no stage " << name << " in report.json";
    return nlohmann::json::object();
  };
  const auto load = stage("profiles.load");
  const auto outliers = stage("filter.statistical_outlier");
  const auto octomap = stage("map.octomap");
  const auto localized = stage("localize.icp");
  const auto multimap = readJson(out / "multimap_stats.json");
  readme.expect("follows case 1 on Multimap 1 with ([0-9.]+) mm to spare", clearance_mm);
  readme.expect("four passes, ([0-9]+) k points", load["points_kept"].get<double>() / 1e3);
  readme.expect("it removes ([0-9][0-9 ]*) points", outliers["points_removed"]);
  readme.expect("insertion of ([0-9]+) k rays", octomap["points_inserted"].get<double>() / 1e3);
  const auto& tree = octomap["octree"];
  readme.expect("The map has ([0-9.]+) M nodes", tree["nodes"].get<double>() / 1e6);
  readme.expect("M nodes, ([0-9]+) k occupied", tree["occupied_leaves"].get<double>() / 1e3);
  readme.expect("k occupied and ([0-9.]+) M free leaves", tree["free_leaves"].get<double>() / 1e6);
  readme.expect("the Multimap keeps ([0-9][0-9 ]*) nodes", multimap["multimap_nodes"]);
  readme.expect("nodes \\(([0-9]+) kB instead of",
                multimap["multimap_memory_bytes"].get<double>() / 1e3);
  readme.expect("kB instead of ([0-9]+) MB\\)",
                multimap["source_memory_bytes"].get<double>() / 1e6);
  readme.expect("localization [0-9.]+ s \\(([0-9.]+) µm and",
                localized["error_vs_ground_truth_m"].get<double>() * 1e6);
  readme.expect("µm and ([0-9.]+)° from the simulation's true pose",
                localized["error_vs_ground_truth_deg"]);

  // The starting guess the README names: the cell layout's nominal pose against the truth.
  const Pose nominal =
      readPartPose(test::sourceDir() / "datasets/box_on_pallet/part/nominal_pose.yaml");
  const Pose truth = YamlNode::loadFile(test::sourceDir() /
                                        "datasets/box_on_pallet/ground_truth.yaml")["T_world_part"]
                         .asPose();
  const Pose off = truth.inverse() * nominal;
  readme.expect("nominal pose ([0-9]+) mm and ([0-9]+)° off", off.translation().norm() * 1e3);
  readme.expect("nominal pose ([0-9]+) mm and ([0-9]+)° off",
                Eigen::AngleAxisd(off.rotation()).angle() * 180.0 / M_PI, 2);

  // `cellmap multimap` on the run's map: from the .bt straight from its node records, from the
  // .ot through the read tree; both the run's own Multimap, byte for byte, with the same table.
  nlohmann::json tables[2];
  for (int k = 0; k < 2; ++k) {
    const std::string map = k == 0 ? "map.bt" : "map.ot";
    const fs::path built = dir.path() / ("from_" + map + ".bt");
    const auto r = test::cellmapCli("multimap " + (out / map).string() + " --path " +
                                    (out / "path_world.yaml").string() +
                                    " --radii 70mm,140mm,250mm --min-voxel 40mm --max-voxel 300mm"
                                    " --json -o " +
                                    built.string());
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_EQ(test::readFile(built), test::readFile(out / "multimap.bt")) << map;
    tables[k] = nlohmann::json::parse(r.out.substr(r.out.find('{')));
    for (const char* key : {"build_seconds", "source", "output"}) tables[k].erase(key);
  }
  EXPECT_EQ(tables[0], tables[1]);
  EXPECT_EQ(tables[0]["source_nodes"], multimap["source_nodes"]);
  EXPECT_EQ(tables[0]["source_memory_bytes"], multimap["source_memory_bytes"]);
  EXPECT_EQ(tables[0]["per_depth"], multimap["per_depth"]);

  // `cellmap check --path` on the run's own maps and world path: on the Multimap the same 341
  // poses as plan.check_path, on the full-resolution map free with more room.
  const auto checkPath = [&](const std::string& map) {
    const auto r =
        test::cellmapCli("check " + (out / map).string() + " --robot " +
                         (test::sourceDir() / "datasets/robots/cellmap_arm/robot.yaml").string() +
                         " --path " + (out / "path_world.yaml").string() + " --step 1mm --json");
    EXPECT_EQ(r.code, 0) << r.out;
    return nlohmann::json::parse(r.out.substr(r.out.find('{')));
  };
  const auto again = checkPath("multimap.bt");
  EXPECT_EQ(again["poses"], 341);
  EXPECT_EQ(again["colliding"], 0);
  const auto full = checkPath("map.bt");
  EXPECT_EQ(full["colliding"], 0);
  configs.expect("on the default's map none collide \\(([0-9.]+) mm clearance\\)",
                 full["min_clearance_m"].get<double>() * 1e3);
}

TEST(RunCli, PaperExperimentFailsItsPathCheckWithExitCode5) {
  const test::TempDir dir;
  const fs::path out = dir.path() / "paper";
  const auto run =
      test::cellmapCli("run " + (test::sourceDir() / "config/paper_case1.yaml").string() +
                       " --quiet -o " + out.string());
  ASSERT_EQ(run.code, 5) << run.out;
  // --quiet keeps warnings: the stage's and the failing verdict, the last line.
  EXPECT_THAT(lastLine(run.out),
              HasSubstr("verdict: fail (stages[10] (plan.check_path): the path "
                        "is not feasible for cellmap_arm on the Multimap: of 341 "
                        "tool poses, 0 unreachable, "));
  EXPECT_THAT(lastLine(run.out), HasSubstr("; exit code 5"));
  // Every output is there: the verdict is an answer, not an error.
  for (const char* f : {"map.bt", "multimap.bt", "path_check.json", "report.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto report = readJson(out / "report.json");
  EXPECT_EQ(report["status"], "ok");
  EXPECT_EQ(report["verdict"], "fail");
  const auto check = readJson(out / "path_check.json");
  EXPECT_EQ(check["poses"], 341);
  EXPECT_GT(check["colliding"], 0);
  EXPECT_EQ(check["unreachable"], 0);
  // The numbers README and config/README.md state.
  const test::Doc readme("README.md");
  const test::Doc configs("config/README.md");
  for (const auto& [doc, pattern] :
       {std::pair{&readme, "Multimap voxel beside the path, ([0-9]+) of ([0-9]+) poses collide"},
        {&configs, "its path check fails \\(([0-9]+) of ([0-9]+) poses collide"},
        {&configs, "there ([0-9]+) of ([0-9]+) poses collide with Multimap 1"}}) {
    doc->expect(pattern, check["colliding"]);
    doc->expect(pattern, check["poses"], 2);
  }
}

}  // namespace
}  // namespace cellmap
