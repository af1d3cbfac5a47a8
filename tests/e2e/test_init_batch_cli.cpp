// The first hour with one's own data, as a user runs it: `cellmap run` stops before its first
// stage on a missing dataset file or an output it cannot write; `import` ends by printing the
// next command; `cellmap init` writes a config that runs (the shipped simulated dataset, a real
// cloud without origins, a real SICK recording); `cellmap batch` runs one config over several
// datasets and sums them up in a table, batch.json and its exit code.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "tests/bad_input/tiny_dataset_case.hpp"
#include "tests/support/cli_run.hpp"
#include "tests/support/doc_numbers.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

/// `cellmap args` run in the folder `dir` (relative paths as a user types them there).
test::CliRun cellmapIn(const fs::path& dir, const std::string& args) {
  return test::runCli("cd '" + dir.string() + "' && " + CELLMAP_EXE, args);
}

/// A tiny valid dataset (one pass, 2 profiles of 2 points 0.2 m in front of the sensor) at `ds`.
void writeTinyDataset(const fs::path& ds) {
  test::writeFile(ds / "dataset.yaml", test::tinyDatasetYaml());
  test::writeFile(ds / "pass_0/profiles.pcd", test::tinyDatasetPcd());
  test::writeFile(ds / "pass_0/stamps.csv", "index,time,encoder\n0,0.1,0\n1,0.2,0\n");
  test::writeFile(ds / "pass_0/poses.tum", "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
}

const std::string kTinyConfig =
    "stages:\n  - stage: profiles.load\n  - stage: map.octomap\n    resolution: 10 mm\n"
    "  - stage: export.octree\n    files: [map.bt]\n";

/// The point spacing init measured (the comment it writes above the resolution) and the
/// resolution it chose, in mm.
std::pair<double, double> initScale(const std::string& yaml) {
  std::smatch spacing, resolution;
  EXPECT_TRUE(std::regex_search(yaml, spacing, std::regex("about ([0-9.]+) mm between"))) << yaml;
  EXPECT_TRUE(std::regex_search(yaml, resolution, std::regex("resolution: ([0-9.]+) mm\n")))
      << yaml;
  if (spacing.empty() || resolution.empty()) return {0, 0};
  return {std::stod(spacing[1]), std::stod(resolution[1])};
}

/// True if the run printed a stage's timing line (it ran).
bool ranAStage(const std::string& out) { return out.find(" s  cloud out") != std::string::npos; }

TEST(PreflightCli, AMissingPassFileStopsTheRunBeforeItsFirstStage) {
  const test::TempDir dir;
  writeTinyDataset(dir.path() / "ds");
  test::writeFile(dir.path() / "run.yaml", "dataset: ds\n" + kTinyConfig);
  const auto good = cellmapIn(dir.path(), "run run.yaml -o good");
  ASSERT_EQ(good.code, 0) << good.out;
  ASSERT_TRUE(ranAStage(good.out)) << good.out;

  fs::remove(dir.path() / "ds/pass_0/poses.tum");
  const auto r = cellmapIn(dir.path(), "run run.yaml -o out");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("passes[0].poses: file does not exist"));
  EXPECT_THAT(r.out, HasSubstr("dataset.yaml:12"));
  EXPECT_FALSE(ranAStage(r.out)) << r.out;
  EXPECT_FALSE(fs::exists(dir.path() / "out")) << "nothing written, not even a failed report";
}

TEST(PreflightCli, AnOutputThatCannotBeWrittenStopsTheRunBeforeItsFirstStage) {
  const test::TempDir dir;
  writeTinyDataset(dir.path() / "ds");
  test::writeFile(dir.path() / "run.yaml", "dataset: ds\n" + kTinyConfig);
  test::writeFile(dir.path() / "a_file", "not a folder\n");
  const auto r = cellmapIn(dir.path(), "run run.yaml -o a_file/out");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_THAT(r.out, HasSubstr("a_file"));
  EXPECT_FALSE(ranAStage(r.out)) << r.out;
}

TEST(InitCli, TheShippedDatasetGetsAConfigThatRunsAndPassesItsPathCheck) {
  const test::TempDir dir;
  const fs::path dataset = test::sourceDir() / "datasets/box_on_pallet";
  const fs::path robot = test::sourceDir() / "datasets/robots/cellmap_arm/robot.yaml";
  const fs::path config = dir.path() / "box.yaml";
  const auto init = test::cellmapCli("init " + dataset.string() + " -o " + config.string() +
                                     " --robot " + robot.string());
  ASSERT_EQ(init.code, 0) << init.out;
  EXPECT_THAT(init.out, HasSubstr("next: cellmap run " + config.string()));
  const std::string yaml = test::readFile(config);
  std::cout << yaml;
  for (const char* stage : {"profiles.load", "map.octomap", "profiles.path", "localize.icp",
                            "multimap.build", "export.multimap", "plan.check_path"})
    EXPECT_THAT(yaml, HasSubstr("- stage: " + std::string(stage))) << stage;
  EXPECT_THAT(yaml, Not(HasSubstr("map.endpoints\n")));
  EXPECT_THAT(yaml, HasSubstr("    resolution: 3.2 mm\n"));
  const test::Doc readme("README.md");
  const auto [spacing, resolution] = initScale(yaml);
  const std::string stated =
      "The shipped simulated scan gets the paper's ([0-9.]+) mm \\(([0-9.]+) mm spacing\\)";
  readme.expect(stated, resolution);
  readme.expect(stated, spacing, 2);

  // Never over an existing file without --force.
  const auto again = test::cellmapCli("init " + dataset.string() + " -o " + config.string());
  EXPECT_EQ(again.code, 2) << again.out;
  EXPECT_THAT(again.out, HasSubstr("--output: " + config.string() + " exists; give --force"));
  EXPECT_EQ(test::readFile(config), yaml);

  const auto run =
      test::cellmapCli("run " + config.string() + " -o " + (dir.path() / "out").string());
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_THAT(run.out, HasSubstr("verdict: pass"));
}

TEST(InitCli, ARealCloudWithoutOriginsIsMappedByItsEndpoints) {
  const fs::path shared = test::sharedData("openlmd_robot_linescan");
  if (shared.empty()) GTEST_SKIP() << "../shared/data/openlmd_robot_linescan is absent";
  const test::TempDir dir;
  const auto imported =
      cellmapIn(dir.path(), "import cloud " + (shared / "downsampled.pcd").string() + " -o ds");
  ASSERT_EQ(imported.code, 0) << imported.out;
  // The import's last line is the next command, and it works as printed.
  const std::string next = "next: cellmap init ds && cellmap run ds/cellmap.yaml";
  EXPECT_THAT(imported.out, HasSubstr("info " + next + "\n"));
  EXPECT_EQ(imported.out.substr(imported.out.size() - next.size() - 1), next + "\n");
  const auto init = cellmapIn(dir.path(), "init ds");
  ASSERT_EQ(init.code, 0) << init.out;
  const std::string yaml = test::readFile(dir.path() / "ds/cellmap.yaml");
  EXPECT_THAT(yaml, HasSubstr("- stage: map.endpoints"));
  EXPECT_THAT(yaml, Not(HasSubstr("- stage: map.octomap")));
  EXPECT_THAT(yaml, HasSubstr("No process_path in dataset.yaml"));
  EXPECT_THAT(yaml, HasSubstr("output: ../out/ds\n"));
  const auto [spacing, resolution] = initScale(yaml);
  const test::Doc readme("README.md");
  readme.expect("the openlmd cloud ([0-9.]+) mm \\(([0-9.]+) mm\\)", resolution);
  readme.expect("the openlmd cloud ([0-9.]+) mm \\(([0-9.]+) mm\\)", spacing, 2);
  const auto run = cellmapIn(dir.path(), "run ds/cellmap.yaml");
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_TRUE(fs::exists(dir.path() / "out/ds/map.bt"));
  EXPECT_THAT(run.out, HasSubstr("verdict: unchecked"));
}

TEST(InitCli, ARealSickRecordingIsMappedWithItsRays) {
  const fs::path shared = test::sharedData("sick_heightmaps");
  if (shared.empty()) GTEST_SKIP() << "../shared/data/sick_heightmaps is absent";
  const test::TempDir dir;
  const auto imported = cellmapIn(
      dir.path(), "import sick-json " + (shared / "StripGroove_image_9.json").string() + " -o ds");
  ASSERT_EQ(imported.code, 0) << imported.out;
  EXPECT_THAT(imported.out, HasSubstr("next: cellmap init ds && cellmap run ds/cellmap.yaml\n"));
  const auto init = cellmapIn(dir.path(), "init ds -o strip.yaml");
  ASSERT_EQ(init.code, 0) << init.out;
  const std::string yaml = test::readFile(dir.path() / "strip.yaml");
  EXPECT_THAT(yaml, HasSubstr("- stage: map.octomap"));
  EXPECT_THAT(yaml, HasSubstr("dataset: ds\n"));
  const auto run = cellmapIn(dir.path(), "run strip.yaml -o out");
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_TRUE(fs::exists(dir.path() / "out/map.bt"));
}

TEST(InitCli, PrintsToStdoutWithADash) {
  const test::TempDir dir;
  writeTinyDataset(dir.path() / "ds");
  const auto r = cellmapIn(dir.path(), "init ds -o -");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("# The pipeline for the dataset tiny", 0), 0u) << r.out;
  EXPECT_FALSE(fs::exists(dir.path() / "ds/cellmap.yaml"));
}

TEST(BatchCli, TwoGoodDatasetsAndABrokenOneMakeThreeRowsAndExitCode2) {
  const test::TempDir dir;
  writeTinyDataset(dir.path() / "a/tiny");
  writeTinyDataset(dir.path() / "b/tiny");
  fs::create_directories(dir.path() / "broken");
  test::writeFile(dir.path() / "run.yaml", kTinyConfig);
  const auto r = cellmapIn(dir.path(), "batch run.yaml a/tiny b/tiny broken -o out --jobs 2");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out,
              ::testing::ContainsRegex("\ndataset +status +verdict +time +slowest stages\n"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex(
                         "\ntiny +ok +unchecked +[0-9.]+ s +[a-z]+\\.[a-z]+ [0-9.]+ s, "));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("\ntiny_2 +ok +unchecked +[0-9.]+ s"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("\nbroken +failed \\(exit 2\\) +- +"));
  EXPECT_THAT(r.out, HasSubstr("broken: the folder has no dataset.yaml (" +
                               (dir.path() / "broken").string() + ")"));
  for (const char* name : {"tiny", "tiny_2"}) {
    EXPECT_TRUE(fs::exists(dir.path() / "out" / name / "map.bt")) << name;
    EXPECT_THAT(test::readFile(dir.path() / "out" / name / "cellmap.log"),
                HasSubstr("map.octomap"));
  }
  EXPECT_THAT(test::readFile(dir.path() / "out/broken/cellmap.log"), HasSubstr("error "));
  const auto j = nlohmann::json::parse(test::readFile(dir.path() / "out/batch.json"));
  ASSERT_EQ(j["datasets"].size(), 3u);
  EXPECT_EQ(j["exit_code"], 2);
  EXPECT_EQ(j["datasets"][0]["status"], "ok");
  EXPECT_EQ(j["datasets"][1]["name"], "tiny_2");
  EXPECT_EQ(j["datasets"][2]["exit_code"], 2);

  // Without the broken one: all pass, exit 0.
  const auto ok = cellmapIn(dir.path(), "batch run.yaml a/tiny b/tiny -o out2");
  EXPECT_EQ(ok.code, 0) << ok.out;
}

TEST(BatchCli, AFailingVerdictIsExitCode5) {
  const test::TempDir dir;
  const auto r =
      test::cellmapCli("batch " + (test::sourceDir() / "config/paper_case1.yaml").string() + " " +
                       (test::sourceDir() / "datasets/box_on_pallet").string() + " -o " +
                       (dir.path() / "out").string());
  EXPECT_EQ(r.code, 5) << r.out;
  EXPECT_THAT(r.out, ::testing::ContainsRegex("\nbox_on_pallet +verdict fail +fail +[0-9.]+ s"));
}

}  // namespace
}  // namespace cellmap
