// The output folder's lock and commit (pipeline/output_folder.hpp), in process; killed writers in
// forked children.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "pipeline/output_folder.hpp"
#include "tests/pipeline/folder_checks.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const OutputFolderOptions kWithManifest{OldFiles::Keep, {"report.failed.json"}, true};

/// Commits `files` (name -> text) into `folder`.
std::vector<ManifestEntry> commitFiles(const fs::path& folder,
                                       const std::map<std::string, std::string>& files,
                                       const OutputFolderOptions& options = kWithManifest) {
  OutputFolder out(folder, options);
  for (const auto& [name, text] : files) test::writeFile(out.staging() / name, text);
  return out.commit();
}

/// Every entry of `dir` (not recursive), by name.
std::set<std::string> entriesOf(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

TEST(OutputFolder, CommitsAWholeFolderWithItsManifest) {
  test::TempDir dir;
  const auto entries = commitFiles(dir / "out", {{"map.bt", "map"}, {"sub/cloud.pcd", "cloud"}});
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].name, "map.bt");
  EXPECT_EQ(entries[0].size, 3u);
  EXPECT_EQ(entries[0].sha256, sha256OfFile(dir / "out" / "map.bt"));
  EXPECT_FALSE(entries[0].kept);
  EXPECT_EQ(test::readFile(dir / "out" / "sub" / "cloud.pcd"), "cloud");
  EXPECT_TRUE(test::matchesItsManifest(dir / "out"));
  // Beside it only the lock: the staging folder is gone.
  EXPECT_EQ(entriesOf(dir.path()), (std::set<std::string>{"out", ".out.lock"}));
}

TEST(OutputFolder, Sha256IsOpenSslsOfTheBytes) {
  test::TempDir dir;
  test::writeFile(dir / "abc", "abc");
  EXPECT_EQ(sha256OfFile(dir / "abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  test::writeFile(dir / "empty", "");
  EXPECT_EQ(sha256OfFile(dir / "empty"),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(OutputFolder, KeepsTheOldFilesItDoesNotWriteAndDropsTheFailedReport) {
  test::TempDir dir;
  const fs::path out = dir / "out";
  commitFiles(out, {{"map.bt", "old map"}, {"sub/a.txt", "a"}});
  test::writeFile(out / "notes.md", "the user's own");
  test::writeFile(out / "sub" / "b.txt", "b");
  test::writeFile(out / "report.failed.json", "{}");
  fs::create_directories(out / "empty_folder");
  fs::create_symlink("notes.md", out / "link");
  struct stat notes_before {};
  ASSERT_EQ(::stat((out / "notes.md").c_str(), &notes_before), 0);

  const auto entries = commitFiles(out, {{"map.bt", "new map"}, {"sub/a.txt", "new a"}});
  EXPECT_EQ(test::readFile(out / "map.bt"), "new map");
  EXPECT_EQ(test::readFile(out / "sub" / "a.txt"), "new a");
  EXPECT_EQ(test::readFile(out / "notes.md"), "the user's own");
  EXPECT_EQ(test::readFile(out / "sub" / "b.txt"), "b");
  EXPECT_TRUE(fs::is_directory(out / "empty_folder"));
  EXPECT_EQ(fs::read_symlink(out / "link"), "notes.md");
  EXPECT_FALSE(fs::exists(out / "report.failed.json"));
  struct stat notes_after {};
  ASSERT_EQ(::stat((out / "notes.md").c_str(), &notes_after), 0);
  EXPECT_EQ(notes_after.st_ino, notes_before.st_ino) << "kept as a hard link, not copied";
  std::set<std::string> kept;
  for (const auto& e : entries)
    if (e.kept) kept.insert(e.name);
  EXPECT_EQ(kept, (std::set<std::string>{"notes.md", "sub/b.txt"}));
  EXPECT_TRUE(test::matchesItsManifest(out));
}

TEST(OutputFolder, DropReplacesTheWholeFolder) {
  test::TempDir dir;
  const fs::path out = dir / "data";
  commitFiles(out, {{"a.txt", "a"}, {"b.txt", "b"}}, {OldFiles::Drop, {}, false});
  commitFiles(out, {{"a.txt", "A"}}, {OldFiles::Drop, {}, false});
  EXPECT_EQ(entriesOf(out), (std::set<std::string>{"a.txt"}));
  EXPECT_EQ(test::readFile(out / "a.txt"), "A");
}

TEST(OutputFolder, AFolderWhereAFileGoesStopsTheCommitAndChangesNothing) {
  test::TempDir dir;
  const fs::path out = dir / "out";
  commitFiles(out, {{"map.bt", "old"}});
  fs::create_directories(out / "blocked.txt" / "inside");
  try {
    commitFiles(out, {{"map.bt", "new"}, {"blocked.txt", "x"}});
    FAIL() << "expected the commit to stop";
  } catch (const OutputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot replace " + (out / "blocked.txt").string()));
    EXPECT_THAT(e.what(), HasSubstr("it is a folder"));
  }
  EXPECT_EQ(test::readFile(out / "map.bt"), "old");
  EXPECT_TRUE(fs::is_directory(out / "blocked.txt" / "inside"));
  EXPECT_EQ(entriesOf(dir.path()), (std::set<std::string>{"out", ".out.lock"}));
}

TEST(OutputFolder, ASecondWriterStopsAtOnceNamingTheFirst) {
  test::TempDir dir;
  const fs::path out = dir / "out";
  commitFiles(out, {{"map.bt", "first"}});
  OutputFolder first(out);
  try {
    OutputFolder second(out);
    FAIL() << "the second writer got the lock";
  } catch (const OutputError& e) {
    EXPECT_EQ(e.exit(), Exit::CannotWrite);
    EXPECT_THAT(e.what(), HasSubstr(out.string() + " is being written by process " +
                                    std::to_string(::getpid())));
  }
  // The first one's staging folder survived the second's attempt.
  EXPECT_TRUE(fs::is_directory(first.staging()));
  test::writeFile(first.staging() / "map.bt", "second");
  (void)first.commit();
  EXPECT_EQ(test::readFile(out / "map.bt"), "second");
}

TEST(OutputFolder, AnUncommittedWriterLeavesTheFolderAsItWas) {
  test::TempDir dir;
  const fs::path out = dir / "out";
  commitFiles(out, {{"map.bt", "good"}});
  {
    OutputFolder failing(out);
    test::writeFile(failing.staging() / "map.bt", "half");
  }
  EXPECT_EQ(test::readFile(out / "map.bt"), "good");
  EXPECT_TRUE(test::matchesItsManifest(out));
  EXPECT_EQ(entriesOf(dir.path()), (std::set<std::string>{"out", ".out.lock"}));
}

TEST(OutputFolder, RepairsWhatKilledWritersLeft) {
  test::TempDir dir;
  const fs::path out = dir / "out";
  commitFiles(out, {{"map.bt", "good"}});
  // A killed writer's staging folder, and an old-version one inside the folder.
  test::writeFile(dir / ".out.staging-999999" / "map.bt", "half");
  test::writeFile(out / ".staging-999998" / "map.bt", "older half");
  // Names that only look alike stay.
  test::writeFile(dir / ".out.staging-12x" / "keep", "");
  test::writeFile(dir / ".outer.staging-5" / "keep", "");
  commitFiles(out, {{"map.bt", "new"}});
  EXPECT_EQ(entriesOf(dir.path()),
            (std::set<std::string>{"out", ".out.lock", ".out.staging-12x", ".outer.staging-5"}));
  EXPECT_FALSE(fs::exists(out / ".staging-999998"));

  // A two-rename commit killed between its renames: the folder is missing, the old one aside.
  fs::rename(out, dir / ".out.old-999997");
  { OutputFolder repair(out); }
  EXPECT_EQ(test::readFile(out / "map.bt"), "new");
  EXPECT_TRUE(test::matchesItsManifest(out));
  // ... and killed after the second: the old one is simply removed.
  test::writeFile(dir / ".out.old-999996" / "map.bt", "older");
  { OutputFolder repair(out); }
  EXPECT_FALSE(fs::exists(dir / ".out.old-999996"));
  EXPECT_EQ(test::readFile(out / "map.bt"), "new");
}

TEST(OutputFolder, RefusesFilesTheRootAndAFolderHoldingTheCurrentOne) {
  test::TempDir dir;
  test::writeFile(dir / "file", "x");
  EXPECT_THROW(OutputFolder(dir / "file"), ConfigError);
  EXPECT_THROW(OutputFolder("/"), ConfigError);
  const fs::path cwd = fs::current_path();
  fs::create_directories(dir / "out" / "inner");
  fs::current_path(dir / "out" / "inner");
  try {
    OutputFolder out(dir / "out");
    ADD_FAILURE() << "an output folder holding the current folder was taken";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("holds the current folder"));
  }
  fs::current_path(cwd);
}

TEST(OutputFolder, ASymlinkedFolderIsCommittedWhereItPoints) {
  test::TempDir dir;
  commitFiles(dir / "real", {{"a.txt", "1"}});
  fs::create_directory_symlink("real", dir / "link");
  commitFiles(dir / "link", {{"a.txt", "2"}});
  EXPECT_TRUE(fs::is_symlink(dir / "link"));
  EXPECT_EQ(test::readFile(dir / "real" / "a.txt"), "2");
}

/// Runs a writer in a child that the commit hook kills at `step`; returns true if it was killed.
bool commitKilledAt(const fs::path& out, int step, bool fallback, const std::string& text) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("CELLMAP_TEST_COMMIT_STOP", std::to_string(step).c_str(), 1);
    if (fallback) ::setenv("CELLMAP_TEST_COMMIT_FALLBACK", "1", 1);
    try {
      commitFiles(out, {{"map.bt", text}, {"map.ot", text + text}});
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) {
    EXPECT_EQ(WEXITSTATUS(status), 0);
  }
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

class KilledCommit : public ::testing::TestWithParam<bool> {};

TEST_P(KilledCommit, LeavesTheOldSetOrTheNewOneAtEveryStep) {
  const bool fallback = GetParam();
  test::TempDir dir;
  if (!fallback && !test::exchangeWorksIn(dir.path()))
    GTEST_SKIP() << "this file system cannot exchange two folders; the two renames are tested";
  const fs::path out = dir / "out";
  commitFiles(out, {{"map.bt", "run 0"}, {"map.ot", "run 0run 0"}, {"user.txt", "mine"}});
  std::string previous = "run 0";
  for (int step = 1; step <= 6; ++step) {
    SCOPED_TRACE("killed at commit step " + std::to_string(step));
    const std::string next = "run " + std::to_string(step);
    const bool killed = commitKilledAt(out, step, fallback, next);
    EXPECT_EQ(killed, step != 5 || fallback) << "step 5 exists only in the fallback";
    if (fallback && step == 4) {
      // Between the two renames: no folder until the next writer puts the old one back.
      EXPECT_FALSE(fs::exists(out));
      { OutputFolder repair(out); }
    }
    ASSERT_TRUE(test::matchesItsManifest(out));
    const std::string now = test::readFile(out / "map.bt");
    EXPECT_TRUE(now == previous || now == next) << now;
    EXPECT_EQ(test::readFile(out / "map.ot"), now + now) << "map.bt and map.ot of one run";
    EXPECT_EQ(test::readFile(out / "user.txt"), "mine");
    EXPECT_EQ(step >= 4 && !(fallback && step == 4), now == next);
    previous = now;
  }
  // The next writer cleans up after them all.
  commitFiles(out, {{"map.bt", "last"}});
  EXPECT_EQ(entriesOf(dir.path()), (std::set<std::string>{"out", ".out.lock"}));
  EXPECT_TRUE(test::matchesItsManifest(out));
}

INSTANTIATE_TEST_SUITE_P(Commit, KilledCommit, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? std::string("TwoRenames") : std::string("Exchange");
                         });

}  // namespace
}  // namespace cellmap
