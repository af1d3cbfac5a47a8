// `cellmap run` as a script or CI runs it, stderr in a file: exactly one line per stage (the
// runner's, with its time), no carriage return or escape sequence, and stdout empty.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "tests/pipeline/tiny_run.hpp"
#include "tests/support/cli_run.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::test {
namespace {

TEST(ProgressCli, StderrInAFileHasOneLinePerStageAndNoCarriageReturn) {
  const TempDir dir;
  for (const auto& [name, bytes] : tinyRunFiles()) writeFile(dir / name, bytes);
  const std::string err = (dir / "stderr.txt").string();
  const std::string out = (dir / "stdout.txt").string();
  const auto run =
      runCli("sh", "-c 'cd " + dir.path().string() + " && " CELLMAP_EXE " run tiny.yaml 2>" + err +
                       " >" + out + "'");
  ASSERT_EQ(run.code, 0) << readFile(err);
  const std::string log = readFile(err);
  EXPECT_EQ(log.find('\r'), std::string::npos) << log;
  EXPECT_EQ(log.find('\033'), std::string::npos) << log;
  EXPECT_EQ(readFile(out), "");  // commands print JSON there: no progress ever
  for (const char* stage : {"profiles.load", "map.octomap", "export.cloud", "export.octree"}) {
    std::istringstream in(log);
    int lines = 0;
    for (std::string line; std::getline(in, line);)
      if (line.find(stage) != std::string::npos) ++lines;
    EXPECT_EQ(lines, 1) << stage << " in\n" << log;
  }
}

TEST(ProgressCli, QuietPrintsNothingOnSuccess) {
  const TempDir dir;
  for (const auto& [name, bytes] : tinyRunFiles()) writeFile(dir / name, bytes);
  const std::string err = (dir / "stderr.txt").string();
  const auto run = runCli("sh", "-c 'cd " + dir.path().string() +
                                    " && " CELLMAP_EXE " run tiny.yaml --quiet 2>" + err + "'");
  ASSERT_EQ(run.code, 0) << readFile(err);
  EXPECT_EQ(readFile(err), "");
}

/// `cellmap ARGS` in `dir` with stderr and stdout in files: (exit code, stdout, stderr).
struct Split {
  int code;
  std::string out, err;
};
Split runSplit(const TempDir& dir, const std::string& args) {
  const std::string err = (dir / "stderr.txt").string();
  const std::string out = (dir / "stdout.txt").string();
  const auto run = runCli("sh", "-c 'cd " + dir.path().string() + " && " CELLMAP_EXE " " + args +
                                    " 2>" + err + " >" + out + "'");
  return {run.code, readFile(out), readFile(err)};
}

void expectPlainLog(const Split& r) {
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\033'), std::string::npos) << r.err;
}

// The commands outside a run show progress the same way: none of it in stdout, which holds only
// their JSON (or nothing), and a log without redraws.
TEST(ProgressCli, MultimapAndImportCloudPrintOnlyTheirOutputOnStdout) {
  const TempDir dir;
  for (const auto& [name, bytes] : tinyRunFiles()) writeFile(dir / name, bytes);
  ASSERT_EQ(runSplit(dir, "run tiny.yaml").code, 0);
  writeFile(dir / "path.yaml",
            "frame: world\nunits: m\nwaypoints:\n  - {position: [0, 0.05, 0]}\n"
            "  - {position: [0, 0.1, 0]}\n");
  const Split mm = runSplit(dir, "multimap out/map.bt --path path.yaml -o mm.bt --json");
  ASSERT_EQ(mm.code, 0) << mm.err;
  expectPlainLog(mm);
  EXPECT_TRUE(nlohmann::json::accept(mm.out)) << mm.out;

  const Split stats = runSplit(dir, "stats out/map.bt --json");
  ASSERT_EQ(stats.code, 0) << stats.err;
  expectPlainLog(stats);
  EXPECT_TRUE(nlohmann::json::accept(stats.out)) << stats.out;

  const Split imported = runSplit(dir, "import cloud out/cloud.pcd -o ds");
  ASSERT_EQ(imported.code, 0) << imported.err;
  expectPlainLog(imported);
  EXPECT_EQ(imported.out, "");
  EXPECT_THAT(imported.err, ::testing::HasSubstr("imported 1 cloud pass"));
}

TEST(ProgressCli, LocalizePrintsOnlyItsJsonOnStdout) {
  CELLMAP_REQUIRE_SHARED_DATA(data, "sick_pointcloud_matching");
  const TempDir dir;
  const Split r = runSplit(
      dir, "localize " + (data / "data.ply").string() + " " + (data / "V2D63xModel.ply").string() +
               " --initial global --units mm --config " +
               (sourceDir() / "config" / "localize_sick_housing.yaml").string() +
               " --viewpoint 0 0 944 -o p.yaml --json");
  ASSERT_EQ(r.code, 0) << r.err;
  expectPlainLog(r);
  EXPECT_TRUE(nlohmann::json::accept(r.out)) << r.out;
}

}  // namespace
}  // namespace cellmap::test
