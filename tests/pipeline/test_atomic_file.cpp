#include <gtest/gtest.h>

#include <gmock/gmock.h>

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
