// Whole `cellmap run`s against the output folder's promises (pipeline/output_folder.hpp): killed
// (SIGKILL) at random moments and at every step of the commit, run two at a time into one
// folder, and run on a full or read-only file system. After each, the folder holds exactly the
// previous run's set or the new run's, byte for byte against its manifest.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <random>
#include <thread>

#include "tests/pipeline/folder_checks.hpp"
#include "tests/pipeline/tiny_run.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

/// A `cellmap` process started in `cwd`, its output in `log`.
struct Process {
  pid_t pid = -1;
  fs::path log;
};

Process start(const fs::path& cwd, const std::vector<std::string>& args,
              const std::vector<std::pair<std::string, std::string>>& env = {},
              const std::string& log_name = "log.txt") {
  Process p;
  p.log = cwd / log_name;
  p.pid = ::fork();
  if (p.pid == 0) {
    if (::chdir(cwd.c_str()) != 0) ::_exit(127);
    const int fd = ::open(p.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
    std::vector<std::string> all{CELLMAP_EXE};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(CELLMAP_EXE, argv.data());
    ::_exit(127);
  }
  return p;
}

/// The exit code, or -(signal) for a process killed by one.
int wait(const Process& p) {
  int status = 0;
  ::waitpid(p.pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

/// Waits until `p` holds the output folder's lock (its staging folder beside `out` appears); false
/// if it has not after a minute.
bool waitForLock(const Process& p, const fs::path& out) {
  const fs::path staging =
      out.parent_path() / ("." + out.filename().string() + ".staging-" + std::to_string(p.pid));
  for (const auto t0 = Clock::now(); !fs::exists(staging);) {
    if (Clock::now() - t0 > std::chrono::seconds(60)) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

std::vector<std::string> runArgs(const std::string& name,
                                 const std::vector<std::string>& sets = {}) {
  std::vector<std::string> args{"run", "tiny.yaml", "--quiet", "--set", "name=" + name};
  for (const auto& s : sets) args.insert(args.end(), {"--set", s});
  return args;
}

/// The name of the run whose report.json the output folder holds.
std::string committedRun(const fs::path& out) {
  return nlohmann::json::parse(readFile(out / "report.json")).at("name").get<std::string>();
}

/// The `error` lines of a log.
std::vector<std::string> errorLines(const fs::path& log) {
  std::vector<std::string> out;
  std::istringstream in(readFile(log));
  for (std::string line; std::getline(in, line);)
    if (line.rfind("error", 0) == 0) out.push_back(line);
  return out;
}

class Commit : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const auto& [name, bytes] : tinyRunFiles()) writeFile(dir_ / name, bytes);
  }
  /// Runs to the end; expects success.
  void runToEnd(const std::string& name, const std::vector<std::string>& sets = {}) {
    const Process p = start(dir_.path(), runArgs(name, sets));
    ASSERT_EQ(wait(p), 0) << readFile(p.log);
    ASSERT_TRUE(matchesItsManifest(out()));
    ASSERT_EQ(committedRun(out()), name);
  }
  [[nodiscard]] fs::path out() const { return dir_ / "out"; }
  /// Nothing beside the output folder but its lock (and what `also` names).
  void expectCleanBeside(const std::set<std::string>& also = {}) const {
    std::set<std::string> expected{"out", ".out.lock", "data", "tiny.yaml", "log.txt"};
    expected.insert(also.begin(), also.end());
    std::set<std::string> present;
    for (const auto& e : fs::directory_iterator(dir_.path()))
      present.insert(e.path().filename().string());
    EXPECT_EQ(present, expected);
  }
  TempDir dir_;
};

TEST_F(Commit, SurvivesSigkillsAtRandomMomentsOfWholeRuns) {
  // How long a whole run takes here, and when it has taken the lock (its staging folder
  // appears): most of a tiny run is the process starting up.
  std::vector<double> ends, locked;
  for (int i = 0; i < 3; ++i) {
    const auto t0 = Clock::now();
    const Process p = start(dir_.path(), runArgs("warm-up " + std::to_string(i)));
    (void)waitForLock(p, out());
    locked.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    ASSERT_EQ(wait(p), 0) << readFile(p.log);
    ends.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::sort(ends.begin(), ends.end());
  std::sort(locked.begin(), locked.end());
  const double end_s = ends[1], locked_s = std::min(locked[1], end_s);
  // Half the kills at any moment of the whole run, half while it holds the lock: its stages,
  // its report, its commit.
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> anytime(0.0, 1.05 * end_s);
  std::uniform_real_distribution<double> working(0.9 * locked_s, 1.05 * end_s);
  const std::vector<std::string> resolutions{
      "map.octomap.resolution=8mm", "map.octomap.resolution=10mm", "map.octomap.resolution=13mm"};

  std::string committed = "warm-up 2";
  int kills = 0, finished = 0;
  for (int i = 0; kills < 200; ++i) {
    const std::string name = "run " + std::to_string(i);
    const double moment = i % 2 ? working(rng) : anytime(rng);
    const Process p = start(dir_.path(), runArgs(name, {resolutions[i % 3]}));
    std::this_thread::sleep_for(std::chrono::duration<double>(moment));
    ::kill(p.pid, SIGKILL);
    const int code = wait(p);
    if (code == -SIGKILL) {
      ++kills;
    } else {
      ASSERT_EQ(code, 0) << readFile(p.log);
      ++finished;
    }
    SCOPED_TRACE(name + (code == 0 ? " finished" : " killed"));
    ASSERT_TRUE(matchesItsManifest(out()));
    const std::string now = committedRun(out());
    ASSERT_TRUE(now == committed || now == name) << now;
    if (code == 0) {
      ASSERT_EQ(now, name);
    }
    committed = now;
  }
  std::printf(
      "[          ] %d SIGKILLs, %d runs that ended first (a run: %.2f s, the lock after %.2f s)\n",
      kills, finished, end_s, locked_s);
  // The next run cleans up whatever the killed ones left beside the folder.
  runToEnd("last");
  expectCleanBeside();
}

TEST_F(Commit, SurvivesASigkillAtEveryStepOfTheCommit) {
  for (const bool fallback : {false, true}) {
    if (!fallback && !exchangeWorksIn(dir_.path())) {
      std::printf("[          ] this file system cannot exchange two folders: two renames only\n");
      continue;
    }
    const std::string mode = fallback ? "two renames" : "exchange";
    std::string previous = mode + " start";
    runToEnd(previous);
    for (int step = 1; step <= 6; ++step) {
      const std::string name = mode + " step " + std::to_string(step);
      SCOPED_TRACE(name);
      std::vector<std::pair<std::string, std::string>> env{
          {"CELLMAP_TEST_COMMIT_STOP", std::to_string(step)}};
      if (fallback) env.emplace_back("CELLMAP_TEST_COMMIT_FALLBACK", "1");
      const Process p = start(dir_.path(), runArgs(name), env);
      const int code = wait(p);
      EXPECT_EQ(code, step == 5 && !fallback ? 0 : -SIGKILL) << readFile(p.log);
      if (fallback && step == 4) {
        // Between the two renames: no folder, the old one aside, until the next writer (the
        // next step's run) puts it back before anything else.
        EXPECT_FALSE(fs::exists(out()));
        const fs::path old = dir_ / (".out.old-" + std::to_string(p.pid));
        ASSERT_TRUE(matchesItsManifest(old));
        EXPECT_EQ(committedRun(old), previous);
        continue;
      }
      ASSERT_TRUE(matchesItsManifest(out()));
      const std::string now = committedRun(out());
      const bool new_set = step >= 4 && !(fallback && step == 4);
      EXPECT_EQ(now, new_set ? name : previous);
      previous = now;
    }
  }
  runToEnd("last");
  expectCleanBeside();
}

TEST_F(Commit, ASecondRunIntoTheFolderStopsAtOnceAndTouchesNothing) {
  runToEnd("first");
  // A slow run: many more rays at a finer resolution. Stopped once it holds the lock.
  const Process a =
      start(dir_.path(), runArgs("slow", {"map.octomap.resolution=1mm"}), {}, "slow.txt");
  const fs::path a_staging = dir_ / (".out.staging-" + std::to_string(a.pid));
  ASSERT_TRUE(waitForLock(a, out())) << readFile(a.log);
  ::kill(a.pid, SIGSTOP);

  // Every file but the stopped run's staging folder and the logs.
  const auto files = [&] {
    std::map<std::string, std::string> all;
    for (const auto& e : fs::recursive_directory_iterator(dir_.path()))
      if (e.is_regular_file() && e.path().string().find(a_staging.string()) != 0 &&
          e.path().filename() != "second.txt" && e.path().filename() != "slow.txt")
        all[e.path().string()] = readFile(e.path());
    return all;
  };
  const auto before = files();

  const auto t1 = Clock::now();
  const Process b = start(dir_.path(), runArgs("second"), {}, "second.txt");
  EXPECT_EQ(wait(b), 3);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t1).count(), 10.0) << "at once";
  const auto errors = errorLines(b.log);
  ASSERT_EQ(errors.size(), 1u) << readFile(b.log);
  EXPECT_THAT(errors[0],
              HasSubstr(out().string() + " is being written by process " + std::to_string(a.pid)));

  EXPECT_EQ(files(), before) << "the second run wrote, changed or removed a file";

  ::kill(a.pid, SIGCONT);
  EXPECT_EQ(wait(a), 0) << readFile(a.log);
  EXPECT_TRUE(matchesItsManifest(out()));
  EXPECT_EQ(committedRun(out()), "slow");
}

TEST_F(Commit, TheLockOfAKilledRunIsTakenOver) {
  runToEnd("first");
  const Process a = start(dir_.path(), runArgs("killed", {"map.octomap.resolution=1mm"}));
  const fs::path a_staging = dir_ / (".out.staging-" + std::to_string(a.pid));
  ASSERT_TRUE(waitForLock(a, out())) << readFile(a.log);
  ::kill(a.pid, SIGKILL);
  EXPECT_EQ(wait(a), -SIGKILL);
  EXPECT_TRUE(fs::exists(a_staging)) << "the killed run left its staging folder";
  runToEnd("next");
  EXPECT_FALSE(fs::exists(a_staging));
  expectCleanBeside();
}

TEST_F(Commit, RunsStartedTogetherCommitOneAfterTheOtherOrStop) {
  runToEnd("first");
  for (int round = 0; round < 4; ++round) {
    const std::string a_name = "a" + std::to_string(round), b_name = "b" + std::to_string(round);
    const Process a = start(dir_.path(), runArgs(a_name), {}, "a.txt");
    const Process b = start(dir_.path(), runArgs(b_name), {}, "b.txt");
    const int a_code = wait(a), b_code = wait(b);
    for (const auto& [code, p] : {std::pair{a_code, a}, std::pair{b_code, b}}) {
      EXPECT_TRUE(code == 0 || code == 3) << readFile(p.log);
      if (code == 3) {
        EXPECT_THAT(readFile(p.log), HasSubstr(" is being written by process "));
      }
    }
    EXPECT_TRUE(a_code == 0 || b_code == 0);
    ASSERT_TRUE(matchesItsManifest(out()));
    const std::string now = committedRun(out());
    EXPECT_TRUE((now == a_name && a_code == 0) || (now == b_name && b_code == 0)) << now;
  }
  fs::remove(dir_ / "a.txt");
  fs::remove(dir_ / "b.txt");
  expectCleanBeside();
}

TEST_F(Commit, AFullDiskSaysSoAndKeepsTheEarlierOutputs) {
  SmallTmpfs small(dir_ / "mnt", 400 * 1024);
  CELLMAP_REQUIRE_TMPFS(small);
  const std::string mnt_out = (dir_ / "mnt" / "out").string();
  // A run that fits: the map alone.
  Process p = start(dir_.path(), {"run", "tiny.yaml", "--quiet", "-o", mnt_out, "--set",
                                  "name=fits", "--set", "export.cloud.files=[cloud.pcd]"});
  ASSERT_EQ(wait(p), 0) << readFile(p.log);
  ASSERT_TRUE(matchesItsManifest(mnt_out));
  const auto before = regularFilesUnder(mnt_out);

  // One that does not: every export at a finer map.
  p = start(dir_.path(), {"run", "tiny.yaml", "--quiet", "-o", mnt_out, "--set", "name=too big",
                          "--set", "map.octomap.resolution=3mm"});
  EXPECT_EQ(wait(p), 3) << readFile(p.log);
  const auto errors = errorLines(p.log);
  ASSERT_EQ(errors.size(), 1u) << readFile(p.log);
  EXPECT_THAT(errors[0], HasSubstr("No space left on device"));
  EXPECT_THAT(errors[0], HasSubstr(mnt_out + "/"));
  EXPECT_THAT(errors[0], HasSubstr("the earlier outputs in " + mnt_out + " are untouched"));
  EXPECT_TRUE(matchesItsManifest(mnt_out));
  EXPECT_EQ(committedRun(mnt_out), "fits");
  auto now = regularFilesUnder(mnt_out);
  now.erase("report.failed.json");
  EXPECT_EQ(now, before);

  // Read-only: the lock cannot even be opened for writing.
  ASSERT_TRUE(small.setReadOnly(true));
  p = start(dir_.path(), {"run", "tiny.yaml", "--quiet", "-o", mnt_out, "--set", "name=ro"});
  EXPECT_EQ(wait(p), 3) << readFile(p.log);
  const auto ro_errors = errorLines(p.log);
  ASSERT_EQ(ro_errors.size(), 1u) << readFile(p.log);
  EXPECT_THAT(ro_errors[0], HasSubstr("Read-only file system"));
  EXPECT_THAT(ro_errors[0], HasSubstr((dir_ / "mnt").string()));
  ASSERT_TRUE(small.setReadOnly(false));
  EXPECT_TRUE(matchesItsManifest(mnt_out));
  EXPECT_EQ(committedRun(mnt_out), "fits");
}

}  // namespace
}  // namespace cellmap::test
