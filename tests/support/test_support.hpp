#pragma once
/// Shared test helpers: a temporary folder per test (so `ctest -j` never collides), the fixed
/// seed, pose comparison, and where the data beside the checkout lives.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "pipeline/core/geometry.hpp"

namespace cellmap::test {

/// The seed every randomized test starts from.
inline constexpr unsigned kSeed = 20261213;

/// A fresh folder under the system temp dir, named after the running test, removed at the end.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const {
    return path_ / name;
  }

 private:
  std::filesystem::path path_;
};

/// Writes text to a file (creating folders) and returns its path.
std::filesystem::path writeFile(const std::filesystem::path& path, const std::string& text);
[[nodiscard]] std::string readFile(const std::filesystem::path& path);

/// The folder `../shared/data/<name>` beside the checkout, or empty if it is absent.
[[nodiscard]] std::filesystem::path sharedData(const std::string& name);
/// The project's source folder (compile definition).
[[nodiscard]] std::filesystem::path sourceDir();

/// Translation within max_m and rotation within max_rad.
[[nodiscard]] ::testing::AssertionResult poseNear(const Pose& estimate, const Pose& truth,
                                                  double max_m, double max_rad);

}  // namespace cellmap::test

/// Skips the test with a clear message when a folder of ../shared/data is absent.
#define CELLMAP_REQUIRE_SHARED_DATA(var, name)                                        \
  const std::filesystem::path var = ::cellmap::test::sharedData(name);                \
  if (var.empty())                                                                    \
  GTEST_SKIP() << "../shared/data/" << (name)                                         \
               << " is absent beside this checkout (it exists only in the project's " \
                  "workplace); skipping the test on real data"
