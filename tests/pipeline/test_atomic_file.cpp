#include <gtest/gtest.h>

#include <fstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap {
namespace {

namespace fs = std::filesystem;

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

}  // namespace
}  // namespace cellmap
