#pragma once
/// Checks of committed output folders (pipeline/output_folder.hpp) shared by the commit tests: a
/// folder against its manifest, byte for byte, and a small tmpfs for disk-full and read-only tests.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <cstdio>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "pipeline/output_folder.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::test {

/// Every regular file under `dir`, relative and '/'-separated.
inline std::set<std::string> regularFilesUnder(const std::filesystem::path& dir) {
  std::set<std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file() && !e.is_symlink())
      out.insert(std::filesystem::relative(e.path(), dir).generic_string());
  return out;
}

/// The folder holds exactly the files its manifest.json lists, each of the listed size and
/// SHA-256, and nothing else but a failed run's report (which lies beside the committed outputs,
/// outside the commit, by design).
inline ::testing::AssertionResult matchesItsManifest(const std::filesystem::path& folder) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(folder)) return ::testing::AssertionFailure() << folder << " is no folder";
  if (!fs::exists(folder / kManifestName))
    return ::testing::AssertionFailure() << folder << " has no " << kManifestName;
  nlohmann::json manifest;
  try {
    manifest = nlohmann::json::parse(readFile(folder / kManifestName));
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "the manifest does not parse: " << e.what();
  }
  std::set<std::string> listed{kManifestName, "report.failed.json"};
  for (const char* part : {"files", "kept"})
    for (const auto& f : manifest.at(part)) {
      const std::string name = f.at("name");
      listed.insert(name);
      const fs::path file = folder / name;
      if (!fs::is_regular_file(file))
        return ::testing::AssertionFailure()
               << "the manifest lists " << name << ", which is absent";
      if (fs::file_size(file) != f.at("size").get<std::uintmax_t>())
        return ::testing::AssertionFailure() << name << " has another size than the manifest's";
      if (sha256OfFile(file) != f.at("sha256").get<std::string>())
        return ::testing::AssertionFailure() << name << " has other bytes than the manifest's";
    }
  const std::set<std::string> present = regularFilesUnder(folder);
  for (const auto& name : present)
    if (!listed.count(name))
      return ::testing::AssertionFailure() << name << " is in the folder but not in its manifest";
  return ::testing::AssertionSuccess();
}

/// Whether the file system of `dir` swaps two folders with renameat2(RENAME_EXCHANGE) (where it
/// does not, the commit falls back to two renames).
inline bool exchangeWorksIn(const std::filesystem::path& dir) {
  const auto a = dir / ".exchange-probe-a", b = dir / ".exchange-probe-b";
  std::filesystem::create_directories(a);
  std::filesystem::create_directories(b);
  const bool ok = ::renameat2(AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE) == 0;
  std::filesystem::remove(a);
  std::filesystem::remove(b);
  return ok;
}

/// A tmpfs of `bytes` mounted at `dir` for the test's lifetime (unmounted at the end), or none
/// where this process may not mount (then mounted() is false and why() says so).
class SmallTmpfs {
 public:
  SmallTmpfs(const std::filesystem::path& dir, std::size_t bytes) : dir_(dir) {
    std::filesystem::create_directories(dir);
    const std::string size = "size=" + std::to_string(bytes);
    if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, size.c_str()) == 0)
      mounted_ = true;
    else
      why_ = std::strerror(errno);
  }
  ~SmallTmpfs() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
  }
  SmallTmpfs(const SmallTmpfs&) = delete;
  SmallTmpfs& operator=(const SmallTmpfs&) = delete;

  [[nodiscard]] bool mounted() const { return mounted_; }
  [[nodiscard]] const std::string& why() const { return why_; }
  /// Makes the file system read-only (true) or writable again.
  bool setReadOnly(bool read_only) {
    unsigned long flags = MS_REMOUNT;
    if (read_only) flags |= MS_RDONLY;
    return ::mount("tmpfs", dir_.c_str(), "tmpfs", flags, nullptr) == 0;
  }

 private:
  std::filesystem::path dir_;
  bool mounted_ = false;
  std::string why_;
};

}  // namespace cellmap::test

/// Skips the test with a clear message where a tmpfs cannot be mounted (not root, a container
/// without CAP_SYS_ADMIN).
#define CELLMAP_REQUIRE_TMPFS(fs)                                   \
  if (!(fs).mounted())                                              \
  GTEST_SKIP() << "cannot mount a small tmpfs here (" << (fs).why() \
               << "): the disk-full and read-only tests need root with CAP_SYS_ADMIN; skipping"
