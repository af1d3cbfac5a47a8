// `mpirun -np N cellmap run` and `cellmap batch` as a user runs them: map.bt and map.ot byte for
// byte those of `method: stock` in one process (2 and 3 ranks, oversubscribed on this machine's
// cores), the run's report on the ranks; a rank that fails or is killed ends the run with one
// message naming it and leaves the output folder as it was; a batch's datasets go round the ranks
// and rank 0 prints the summary. Skipped where the build has no MPI or mpirun is absent.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/cli_run.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

#define CELLMAP_REQUIRE_MPIRUN()                                                            \
  do {                                                                                      \
    if (!CELLMAP_BUILT_WITH_MPI) GTEST_SKIP() << "this build has no MPI (CELLMAP_MPI=OFF)"; \
    if (std::string(CELLMAP_MPIRUN).empty() || !fs::exists(CELLMAP_MPIRUN))                 \
      GTEST_SKIP() << "mpirun not found (apt install openmpi-bin)";                         \
  } while (false)

/// `env mpirun -np N cellmap args`, at most a minute (a hung rank fails the test, not CI).
test::CliRun mpirun(int ranks, const std::string& args, const std::string& env = "") {
  return test::runCli("timeout 60 env " + env + " " + CELLMAP_MPIRUN,
                      "-np " + std::to_string(ranks) +
                          " --oversubscribe --allow-run-as-root -x CELLMAP_TEST_RANK_FAULT " +
                          CELLMAP_EXE + " " + args);
}

/// A small pipeline of the shipped dataset: one pass, a crop of the box, a 6.4 mm map (`tiles`:
/// written as a tile folder of 205 mm tiles, no export).
fs::path writeConfig(const fs::path& dir, bool tiles = false) {
  const fs::path config = dir / (tiles ? "small_tiles.yaml" : "small.yaml");
  std::ofstream(config) << "dataset: "
                        << (test::sourceDir() / "datasets" / "box_on_pallet").string()
                        << "\noutput: out\nstages:\n"
                           "  - stage: profiles.load\n    passes: [pass_0]\n"
                           "  - stage: filter.crop_box\n    min: [-0.3 m, -0.3 m, 0.0 m]\n"
                           "    max: [0.3 m, 0.3 m, 0.6 m]\n"
                           "  - stage: map.octomap\n    resolution: 6.4 mm\n"
                        << (tiles ? "    output: tiles\n    tile_depth: 11\n"
                                  : "  - stage: export.octree\n    files: [map.bt, map.ot]\n");
  return config;
}

class MpiCli : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = writeConfig(dir_.path());
    stock_ = dir_.path() / "stock";
    const auto r = test::cellmapCli("run " + config_.string() +
                                    " --set map.octomap.method=stock -q -o " + stock_.string());
    ASSERT_EQ(r.code, 0) << r.out;
  }
  test::TempDir dir_;
  fs::path config_, stock_;
};

TEST_F(MpiCli, RanksWriteTheMapsOfStockByteForByte) {
  CELLMAP_REQUIRE_MPIRUN();
  for (const int n : {2, 3}) {
    const fs::path out = dir_.path() / ("ranks" + std::to_string(n));
    const auto r = mpirun(n, "run " + config_.string() + " -q -o " + out.string());
    ASSERT_EQ(r.code, 0) << r.out;
    for (const char* map : {"map.bt", "map.ot"}) {
      const std::string stock = test::readFile(stock_ / map);
      ASSERT_GT(stock.size(), 10'000u);
      EXPECT_TRUE(test::readFile(out / map) == stock)
          << map << " of " << n << " ranks differs from stock";
    }
    // The report tells how the work went round.
    std::ifstream in(out / "report.json");
    const auto report = nlohmann::json::parse(in);
    nlohmann::json octomap;
    for (const auto& s : report["stages"])
      if (s["name"] == "map.octomap") octomap = s["stats"];
    ASSERT_TRUE(octomap.contains("ranks")) << octomap.dump(2);
    EXPECT_EQ(octomap["ranks"]["ranks"], n);
    std::size_t updates = 0;
    for (const auto& rank : octomap["ranks"]["per_rank"]) {
      EXPECT_GT(rank["tiles"].get<std::size_t>(), 0u) << octomap.dump(2);
      updates += rank["voxel_updates"].get<std::size_t>();
    }
    EXPECT_EQ(updates, octomap["voxel_updates"].get<std::size_t>());
  }
}

TEST_F(MpiCli, RanksWriteATileFolderThatMergesIntoStocksMaps) {
  CELLMAP_REQUIRE_MPIRUN();
  const fs::path config = writeConfig(dir_.path(), true);
  for (const int n : {2, 3}) {
    const fs::path out = dir_.path() / ("tiles" + std::to_string(n));
    const auto r = mpirun(n, "run " + config.string() + " -q -o " + out.string());
    ASSERT_EQ(r.code, 0) << r.out;
    // One manifest part per rank, every rank's tiles in the one folder.
    for (int w = 0; w < n; ++w)
      EXPECT_TRUE(fs::exists(out / "tiles" / ("tiles-" + std::to_string(w) + ".yaml"))) << w;
    EXPECT_FALSE(fs::exists(out / "map.bt"));
    for (const char* map : {"map.bt", "map.ot"}) {
      const fs::path merged = dir_.path() / (std::to_string(n) + "_" + map);
      const auto m =
          test::cellmapCli("merge " + (out / "tiles").string() + " -o " + merged.string());
      ASSERT_EQ(m.code, 0) << m.out;
      EXPECT_TRUE(test::readFile(merged) == test::readFile(stock_ / map))
          << map << " merged from " << n << " ranks' tiles differs from stock";
    }
  }
}

/// Whether `text` holds `part` exactly once.
bool once(const std::string& text, const std::string& part) {
  const auto first = text.find(part);
  return first != std::string::npos && text.find(part, first + 1) == std::string::npos;
}

/// A run into `out` (holding stock's outputs first) with the fault `fault` on rank 1; checks it
/// stopped, did not hang and left map.bt as it was.
test::CliRun faultyRun(const fs::path& config, const fs::path& stock, const fs::path& out,
                       const std::string& fault) {
  fs::copy(stock, out, fs::copy_options::recursive);
  const std::string before = test::readFile(out / "map.bt");
  const auto r = mpirun(2, "run " + config.string() + " -q -o " + out.string(),
                        "CELLMAP_TEST_RANK_FAULT=" + fault);
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.code, 124) << "rank 0 hung waiting for the failed rank: " << r.out;
  EXPECT_EQ(test::readFile(out / "map.bt"), before);
  return r;
}

TEST_F(MpiCli, AFailingRankEndsTheRunWithOneMessageAndTheOutputStays) {
  CELLMAP_REQUIRE_MPIRUN();
  const fs::path out = dir_.path() / "out";
  const auto r = faultyRun(config_, stock_, out, "throw:1");
  EXPECT_TRUE(once(r.out, "rank 1 of 2: tile ")) << r.out;
  EXPECT_THAT(r.out, HasSubstr("failed as the test asked"));
  EXPECT_THAT(r.out, HasSubstr("untouched"));
  EXPECT_TRUE(fs::exists(out / "report.failed.json"));
}

TEST_F(MpiCli, AKilledRankEndsTheRunAndTheOutputStays) {
  CELLMAP_REQUIRE_MPIRUN();
  const fs::path out = dir_.path() / "out";
  const auto r = faultyRun(config_, stock_, out, "kill:1");
  EXPECT_THAT(r.out, HasSubstr("rank 1"));
  // The next run into the folder is not blocked by what the killed one left.
  const auto again = test::cellmapCli("run " + config_.string() + " -q -o " + out.string());
  EXPECT_EQ(again.code, 0) << again.out;
}

TEST_F(MpiCli, ABatchGoesRoundTheRanksAndRankZeroSumsItUp) {
  CELLMAP_REQUIRE_MPIRUN();
  const fs::path ds = test::sourceDir() / "datasets" / "box_on_pallet";
  const fs::path out = dir_.path() / "batch";
  const auto r = mpirun(2, "batch " + config_.string() + " " + ds.string() + " " + ds.string() +
                               " " + ds.string() + " -o " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(once(r.out, "slowest stages")) << r.out;
  std::ifstream in(out / "batch.json");
  const auto batch = nlohmann::json::parse(in);
  ASSERT_EQ(batch["datasets"].size(), 3u);
  for (const auto& d : batch["datasets"]) {
    EXPECT_EQ(d["status"], "ok") << d.dump(2);
    EXPECT_EQ(test::readFile(fs::path(d["output"].get<std::string>()) / "map.bt"),
              test::readFile(stock_ / "map.bt"));
  }
}

}  // namespace
}  // namespace cellmap
