// `cellmap run` as a script or CI runs it, stderr in a file: exactly one line per stage (the
// runner's, with its time), no carriage return or escape sequence, and stdout empty.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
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

}  // namespace
}  // namespace cellmap::test
