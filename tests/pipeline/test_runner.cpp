#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "pipeline/runner.hpp"
#include "tests/pipeline/folder_checks.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

/// Makes a cloud of `points` points.
class SourceStage final : public Stage {
 public:
  struct Config {
    int points = 10;
    void visit(FieldVisitor& v) {
      v.integer("points", points, "points to make", Range::atLeast(0));
    }
  };
  explicit SourceStage(Config c) : config_(c) {}
  std::vector<Port> inputs() const override { return {}; }
  std::vector<Port> outputs() const override { return {port<SensorCloud>("cloud")}; }
  void run(StageContext& ctx) override {
    SensorCloud cloud;
    cloud.passes = {"p"};
    cloud.profiles.resize(1);
    for (int i = 0; i < config_.points; ++i) cloud.push(Eigen::Vector3f(float(i), 0, 0), 0);
    ctx.artifacts().put("cloud", std::move(cloud));
  }
  Config config_;
};

/// Keeps every other point.
class HalveStage final : public Stage {
 public:
  struct Config {
    void visit(FieldVisitor&) {}
  };
  explicit HalveStage(Config) {}
  std::vector<Port> inputs() const override { return {port<SensorCloud>("cloud")}; }
  std::vector<Port> outputs() const override { return {port<SensorCloud>("cloud")}; }
  void run(StageContext& ctx) override {
    const auto& in = ctx.artifacts().get<SensorCloud>("cloud");
    std::vector<bool> keep(in.size());
    for (std::size_t i = 0; i < keep.size(); ++i) keep[i] = i % 2 == 0;
    ctx.artifacts().put("cloud", selectPoints(in, keep));
  }
};

/// Writes the cloud's size into a text file; fails if asked to.
class WriteStage final : public Stage {
 public:
  struct Config {
    std::string file = "count.txt";
    bool fail = false;
    void visit(FieldVisitor& v) {
      v.text("file", file, "output file name");
      v.flag("fail", fail, "throw instead of writing");
    }
  };
  explicit WriteStage(Config c) : config_(std::move(c)) {}
  std::vector<Port> inputs() const override { return {port<SensorCloud>("cloud")}; }
  std::vector<Port> outputs() const override { return {}; }
  void run(StageContext& ctx) override {
    if (config_.fail) throw InputError("the disk is on fire");
    std::ofstream(ctx.output(config_.file)) << ctx.artifacts().get<SensorCloud>("cloud").size();
    ctx.warn("a warning for the report");
  }
  Config config_;
};

/// Judges the cloud: passes if it holds at least `min_points`.
class JudgeStage final : public Stage {
 public:
  struct Config {
    int min_points = 1;
    void visit(FieldVisitor& v) {
      v.integer("min_points", min_points, "points needed to pass", Range::atLeast(0));
    }
  };
  explicit JudgeStage(Config c) : config_(c) {}
  std::vector<Port> inputs() const override { return {port<SensorCloud>("cloud")}; }
  std::vector<Port> outputs() const override { return {}; }
  void run(StageContext& ctx) override {
    const auto n = ctx.artifacts().get<SensorCloud>("cloud").size();
    ctx.judge(static_cast<int>(n) >= config_.min_points,
              std::to_string(n) + " points, " + std::to_string(config_.min_points) + " needed");
  }
  Config config_;
};

Registry testRegistry() {
  Registry r;
  r.add(stageInfo<JudgeStage>("test.judge", "judges the point count"));
  r.add(stageInfo<SourceStage>("test.source", "makes points"));
  r.add(stageInfo<HalveStage>("test.halve", "keeps every other point"));
  r.add(stageInfo<WriteStage>("test.write", "writes a count"));
  return r;
}

class Runner : public ::testing::Test {
 protected:
  fs::path config(const std::string& text) {
    return test::writeFile(dir_ / "cfg" / "pipe.yaml", text);
  }
  std::string planError(const std::string& text, const std::vector<std::string>& sets = {}) {
    try {
      (void)loadPlan(registry_, config(text), sets);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  }
  test::TempDir dir_;
  Registry registry_ = testRegistry();
};

const char* kPipeline =
    "output: ../out\n"
    "stages:\n"
    "  - stage: test.source\n"
    "    points: 10\n"
    "  - stage: test.halve\n"
    "  - stage: test.write\n";

TEST_F(Runner, RunsStagesInOrderAndWritesOutputsAndReport) {
  Plan plan = loadPlan(registry_, config(kPipeline));
  EXPECT_EQ(plan.output, (dir_.path() / "out").lexically_normal());
  const RunResult result = runPlan(plan, RunOptions{false});
  EXPECT_EQ(test::readFile(dir_ / "out/count.txt"), "5");
  ASSERT_TRUE(fs::exists(dir_ / "out/report.json"));
  const auto& r = result.report;
  EXPECT_EQ(r["status"], "ok");
  EXPECT_EQ(r["cellmap_version"], version());
  ASSERT_EQ(r["stages"].size(), 3u);
  EXPECT_EQ(r["stages"][0]["config"]["points"], 10);
  EXPECT_EQ(r["stages"][1]["inputs"]["cloud"], 10);
  EXPECT_EQ(r["stages"][1]["outputs"]["cloud"], 5);
  EXPECT_EQ(r["stages"][2]["warnings"][0], "a warning for the report");
  EXPECT_GE(r["stages"][0]["seconds"].get<double>(), 0.0);
  // The report names the manifest, and the folder is what the manifest says.
  EXPECT_EQ(r["manifest"], "manifest.json");
  EXPECT_EQ(nlohmann::json::parse(test::readFile(dir_ / "out/report.json"))["manifest"],
            "manifest.json");
  EXPECT_TRUE(test::matchesItsManifest(dir_ / "out"));
  // No staging leftovers beside the folder, only its lock.
  for (const auto& e : fs::directory_iterator(dir_.path()))
    EXPECT_EQ(e.path().filename().string().find(".staging"), std::string::npos) << e.path();
  EXPECT_TRUE(fs::exists(dir_ / ".out.lock"));
}

TEST_F(Runner, VerdictIsUncheckedPassOrFailFromTheJudgingStages) {
  {
    Plan plan = loadPlan(registry_, config(kPipeline));
    const RunResult r = runPlan(plan, RunOptions{false});
    EXPECT_EQ(r.verdict, Verdict::Unchecked);
    EXPECT_EQ(r.report["verdict"], "unchecked");
    EXPECT_TRUE(r.report["judgements"].empty());
  }
  const std::string judged = std::string(kPipeline) +
                             "  - stage: test.judge\n    min_points: 3\n"
                             "  - stage: test.judge\n    min_points: 5\n";
  {
    Plan plan = loadPlan(registry_, config(judged));
    const RunResult r = runPlan(plan, RunOptions{false});
    EXPECT_EQ(r.verdict, Verdict::Pass);
    EXPECT_EQ(r.report["verdict"], "pass");
    ASSERT_EQ(r.report["judgements"].size(), 2u);
    EXPECT_EQ(r.report["judgements"][1]["stage"], "stages[4] (test.judge)");
    EXPECT_EQ(r.report["judgements"][1]["pass"], true);
    EXPECT_EQ(r.report["judgements"][1]["summary"], "5 points, 5 needed");
    EXPECT_TRUE(r.report["stages"][4]["warnings"].empty());
    const auto written = nlohmann::json::parse(test::readFile(dir_ / "out/report.json"));
    EXPECT_EQ(written["verdict"], "pass");
  }
  {
    // One failing judgement makes the verdict fail; the outputs are still written, and the
    // failure is a warning of its stage.
    Plan plan = loadPlan(registry_, config(judged), {"stages[4].min_points=6"});
    const RunResult r = runPlan(plan, RunOptions{false});
    EXPECT_EQ(r.verdict, Verdict::Fail);
    EXPECT_EQ(r.report["verdict"], "fail");
    EXPECT_EQ(r.report["status"], "ok");
    ASSERT_EQ(r.judgements.size(), 2u);
    EXPECT_EQ(r.judgements[1], "stages[4] (test.judge): 5 points, 6 needed");
    EXPECT_EQ(r.report["stages"][4]["warnings"][0], "5 points, 6 needed");
    EXPECT_EQ(test::readFile(dir_ / "out/count.txt"), "5");
    const auto written = nlohmann::json::parse(test::readFile(dir_ / "out/report.json"));
    EXPECT_EQ(written["verdict"], "fail");
  }
}

TEST_F(Runner, SetOverridesByStageNameAndIndex) {
  Plan plan =
      loadPlan(registry_, config(kPipeline), {"test.source.points=40", "stages[2].file=n.txt"});
  (void)runPlan(plan, RunOptions{false});
  EXPECT_EQ(test::readFile(dir_ / "out/n.txt"), "20");
  EXPECT_EQ(plan.stages[0].config["points"], 40);
}

TEST_F(Runner, SetErrorsNameTheOverride) {
  EXPECT_THAT(
      planError(kPipeline, {"test.source.points=-1"}),
      HasSubstr(
          "stages[0] (test.source).points: must be >= 0, got -1 (--set test.source.points=-1)"));
  EXPECT_THAT(planError(kPipeline, {"test.source.pionts=3"}), HasSubstr("pionts: unknown key"));
  EXPECT_THAT(planError(kPipeline, {"nothing.here.x=3"}),
              HasSubstr("no stage of this pipeline matches"));
  EXPECT_THAT(planError(kPipeline, {"points"}), HasSubstr("expected KEY=VALUE"));
  EXPECT_THAT(planError(kPipeline, {"stages[9].x=1"}), HasSubstr("the pipeline has 3 stages"));
  const std::string twice = std::string(kPipeline) + "  - stage: test.write\n";
  EXPECT_THAT(planError(twice, {"test.write.file=a"}),
              HasSubstr("appears more than once (stages[2], stages[3])"));
}

TEST_F(Runner, MisspeltKeyFailsWithFileLineAndWritesNothing) {
  const std::string text = "output: ../out\nstages:\n  - stage: test.source\n    ponits: 3\n";
  const std::string msg = planError(text);
  EXPECT_THAT(msg, HasSubstr("stages[0] (test.source).ponits: unknown key"));
  EXPECT_THAT(msg, HasSubstr("pipe.yaml:4"));
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(Runner, UnknownStageListsTheStages) {
  const std::string msg = planError("stages:\n  - stage: test.sauce\n");
  EXPECT_THAT(msg, HasSubstr("stages[0].stage: unknown stage 'test.sauce'"));
  EXPECT_THAT(msg, HasSubstr("test.halve, test.judge, test.source, test.write"));
  EXPECT_THAT(msg, HasSubstr("pipe.yaml:2"));
}

TEST_F(Runner, MissingInputNamesBothStageAndArtifact) {
  const std::string msg = planError("stages:\n  - stage: test.halve\n");
  EXPECT_THAT(msg, HasSubstr("stages[0] (test.halve): needs the SensorCloud 'cloud', which no "
                             "earlier stage produces"));
}

TEST_F(Runner, TopLevelErrors) {
  EXPECT_THAT(planError("stages: []\n"), HasSubstr("expected a non-empty list of stages"));
  EXPECT_THAT(planError("output: x\n"), HasSubstr("missing key 'stages'"));
  EXPECT_THAT(planError("outptu: x\nstages:\n  - stage: test.source\n"),
              HasSubstr("outptu: unknown key"));
  EXPECT_THAT(planError("stages:\n  - test.source\n"),
              HasSubstr("expected a map with the key 'stage'"));
  EXPECT_THAT(planError("stages: [\n"), HasSubstr("not valid YAML"));
  try {
    (void)loadPlan(registry_, dir_ / "missing.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing.yaml"));
  }
}

TEST_F(Runner, TopLevelKeysAreCheckedBeforeAnythingRuns) {
  EXPECT_THAT(planError("dataset: nowhere\nstages:\n  - stage: test.source\n"),
              HasSubstr("dataset: no such folder"));
  EXPECT_THAT(planError("dataset: nowhere\nstages:\n  - stage: test.source\n"),
              HasSubstr("pipe.yaml:1"));
  EXPECT_THAT(
      planError(kPipeline, {"dataset=/no/such/folder"}),
      HasSubstr("dataset: no such folder: /no/such/folder (--set dataset=/no/such/folder)"));
  const Plan plan = loadPlan(registry_, config(kPipeline), {"name=nightly"});
  EXPECT_EQ(plan.name, "nightly");
  try {
    (void)loadPlan(registry_, dir_.path());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("is not a file"));
  }
}

TEST_F(Runner, StaleStagingIsRemovedAndABlockedTargetStopsTheCommit) {
  fs::create_directories(dir_ / ".out.staging-999999" / "junk");
  Plan plan = loadPlan(registry_, config(kPipeline));
  (void)runPlan(plan, RunOptions{false});
  EXPECT_FALSE(fs::exists(dir_ / ".out.staging-999999"));

  // A folder where an output file should go: nothing is replaced, no staging is left.
  Plan two = loadPlan(
      registry_, config(std::string(kPipeline) + "  - stage: test.write\n    file: blocked.txt\n"),
      {"test.source.points=2"});
  fs::create_directories(dir_ / "out" / "blocked.txt");
  try {
    (void)runPlan(two, RunOptions{false});
    FAIL() << "expected the commit to stop";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit(), Exit::CannotWrite);
    EXPECT_THAT(e.what(), HasSubstr("blocked.txt: it is a folder"));
    EXPECT_THAT(e.what(),
                HasSubstr("the earlier outputs in " + (dir_ / "out").string() + " are untouched"));
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
  }
  EXPECT_EQ(test::readFile(dir_ / "out/count.txt"), "5");
  EXPECT_TRUE(fs::is_directory(dir_ / "out" / "blocked.txt"));
  for (const auto& e : fs::directory_iterator(dir_.path()))
    EXPECT_EQ(e.path().filename().string().find(".staging"), std::string::npos) << e.path();
}

TEST_F(Runner, FailedStageLeavesEarlierOutputsUntouched) {
  Plan good = loadPlan(registry_, config(kPipeline));
  (void)runPlan(good, RunOptions{false});
  const std::string report_before = test::readFile(dir_ / "out/report.json");

  Plan bad =
      loadPlan(registry_, config(kPipeline), {"test.source.points=2", "test.write.fail=true"});
  try {
    (void)runPlan(bad, RunOptions{false});
    FAIL() << "expected the run to fail";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("stages[2] (test.write): the disk is on fire; the earlier "
                                    "outputs in " +
                                    (dir_ / "out").string() +
                                    " are untouched; this run's report "
                                    "is " +
                                    (dir_ / "out" / "report.failed.json").string()));
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
  }
  EXPECT_EQ(test::readFile(dir_ / "out/count.txt"), "5");
  EXPECT_EQ(test::readFile(dir_ / "out/report.json"), report_before);
  const auto failed = nlohmann::json::parse(test::readFile(dir_ / "out/report.failed.json"));
  EXPECT_EQ(failed["status"], "failed");
  EXPECT_EQ(failed["failure"]["stage"], "test.write");
  EXPECT_EQ(failed["failure"]["index"], 2);

  // A later good run clears the failure report.
  Plan again = loadPlan(registry_, config(kPipeline));
  (void)runPlan(again, RunOptions{false});
  EXPECT_FALSE(fs::exists(dir_ / "out/report.failed.json"));
}

TEST(Registry, RejectsBadNamesAndDuplicates) {
  Registry r;
  EXPECT_THROW(r.add(stageInfo<HalveStage>("halve", "")), Error);
  r.add(stageInfo<HalveStage>("a.b", ""));
  EXPECT_THROW(r.add(stageInfo<HalveStage>("a.b", "")), Error);
}

}  // namespace
}  // namespace cellmap
