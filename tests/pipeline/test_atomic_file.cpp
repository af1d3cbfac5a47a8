#include <gtest/gtest.h>

#include <gmock/gmock.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "tests/pipeline/folder_checks.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(AtomicFile, FailedWriteLeavesGoodFileAndNoTemporary) {
  test::TempDir dir;
  const fs::path target = dir / "map.bt";
  writeTextAtomically(target, "good");
  EXPECT_THROW(writeAtomically(target,
                               [](const fs::path& tmp) {
                                 std::ofstream(tmp) << "half";
                                 throw std::runtime_error("interrupted");
                                 return true;
                               }),
               Error);
  EXPECT_THROW(writeAtomically(target, [](const fs::path&) { return false; }), Error);
  EXPECT_EQ(test::readFile(target), "good");
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
}

TEST(AtomicFile, TemporaryKeepsTheExtension) {
  test::TempDir dir;
  writeAtomically(dir / "cloud.pcd", [](const fs::path& tmp) {
    EXPECT_EQ(tmp.extension(), ".pcd");
    EXPECT_EQ(tmp.parent_path(), tmp.parent_path());
    std::ofstream(tmp) << "x";
    return true;
  });
  EXPECT_EQ(test::readFile(dir / "cloud.pcd"), "x");
}

TEST(AtomicFile, TemporariesOfKilledWritersAreRemovedOthersKept) {
  test::TempDir dir;
  // A process that has exited: its pid names no process now (reuse within the test is unlikely).
  const pid_t dead = ::fork();
  ASSERT_GE(dead, 0);
  if (dead == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(dead, nullptr, 0), dead);
  const std::string d = std::to_string(dead);
  const auto make = [&](const std::string& name) { std::ofstream(dir / name) << "x"; };
  make(".map.tmp" + d + "_0.bt");                            // a killed writer's
  make(".map.tmp" + d + "_7.bt");                            // another of its
  make(".map.tmp" + std::to_string(::getppid()) + "_0.bt");  // a running writer's
  make(".map.tmp" + d + "_0.ot");                            // another file's
  make(".other.tmp" + d + "_0.bt");                          // another file's
  make(".map.tmpx_0.bt");                                    // not one of ours
  writeTextAtomically(dir / "map.bt", "new");
  EXPECT_EQ(test::readFile(dir / "map.bt"), "new");
  EXPECT_FALSE(fs::exists(dir / (".map.tmp" + d + "_0.bt")));
  EXPECT_FALSE(fs::exists(dir / (".map.tmp" + d + "_7.bt")));
  EXPECT_TRUE(fs::exists(dir / (".map.tmp" + std::to_string(::getppid()) + "_0.bt")));
  EXPECT_TRUE(fs::exists(dir / (".map.tmp" + d + "_0.ot")));
  EXPECT_TRUE(fs::exists(dir / (".other.tmp" + d + "_0.bt")));
  EXPECT_TRUE(fs::exists(dir / ".map.tmpx_0.bt"));
}

TEST(AtomicFile, DiskFullAndReadOnlyGiveErrnosWordsAndKeepTheOldFile) {
  test::TempDir dir;
  test::SmallTmpfs small(dir / "mnt", 256 * 1024);
  CELLMAP_REQUIRE_TMPFS(small);
  const fs::path target = dir / "mnt" / "map.bt";
  writeTextAtomically(target, "good");
  try {
    writeTextAtomically(target, std::string(1024 * 1024, 'x'));
    FAIL() << "a 1 MiB file fit on a 256 kiB file system";
  } catch (const OutputError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("cannot write " + target.string() + ": No space left on device"));
  }
  // A writer that fails without saying why: the folder is probed.
  try {
    writeAtomically(target, [](const fs::path& tmp) {
      std::ofstream out(tmp, std::ios::binary);
      const std::string block(64 * 1024, 'y');
      for (int i = 0; i < 16 && out; ++i) out << block;
      errno = 0;
      return false;
    });
    FAIL();
  } catch (const OutputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("No space left on device"));
  }
  EXPECT_EQ(test::readFile(target), "good");
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir / "mnt")) ++files;
  EXPECT_EQ(files, 1) << "no temporary left";

  ASSERT_TRUE(small.setReadOnly(true));
  try {
    writeTextAtomically(target, "new");
    FAIL();
  } catch (const OutputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("Read-only file system"));
  }
  EXPECT_EQ(test::readFile(target), "good");
  ASSERT_TRUE(small.setReadOnly(false));
}

}  // namespace
}  // namespace cellmap
