#include "pipeline/output_folder.hpp"

#include <fcntl.h>
#include <openssl/evp.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "pipeline/atomic_file.hpp"
#include "pipeline/core/error.hpp"

namespace cellmap {

namespace fs = std::filesystem;

namespace {

/// The test hook: CELLMAP_TEST_COMMIT_STOP=k kills this process at commit step k.
void commitStep(int step) {
  const char* stop = std::getenv("CELLMAP_TEST_COMMIT_STOP");
  if (stop != nullptr && std::atoi(stop) == step) std::raise(SIGKILL);
}

bool exchangeRefused() {
  const char* v = std::getenv("CELLMAP_TEST_COMMIT_FALLBACK");
  return v != nullptr && std::string(v) == "1";
}

/// `name` is `.<base>.<tag>-<digits>`: a staging or old folder of a writer of `base`.
bool isSiblingOf(const std::string& name, const std::string& base, const std::string& tag) {
  const std::string prefix = "." + base + "." + tag + "-";
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return false;
  return std::all_of(name.begin() + static_cast<std::ptrdiff_t>(prefix.size()), name.end(),
                     [](char c) { return c >= '0' && c <= '9'; });
}

/// The pid a lock holder wrote into the lock file, or "" if none is there (yet).
std::string holderOf(const fs::path& lock_file) {
  for (int attempt = 0; attempt < 20; ++attempt) {
    std::ifstream in(lock_file);
    std::string pid;
    in >> pid;
    if (!pid.empty() &&
        std::all_of(pid.begin(), pid.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return pid;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // the holder is writing it
  }
  return {};
}

void removeAll(const fs::path& path) {
  std::error_code ec;
  fs::remove_all(path, ec);
  if (ec) spdlog::warn("could not remove {}: {}", path.string(), ec.message());
}

/// Carries the entries of `old_dir` that `new_dir` does not hold into it: folders made, files
/// hard-linked (copied where links fail), symbolic links copied. `shown` names old_dir for
/// messages.
void keepOldFiles(const fs::path& old_dir, const fs::path& new_dir, const fs::path& shown,
                  const std::set<std::string>& skip, std::set<fs::path>& kept,
                  const fs::path& rel = {}) {
  std::error_code ec;
  fs::directory_iterator it(old_dir, ec);
  if (ec) throw OutputError("cannot read the folder " + shown.string() + ": " + ec.message());
  for (const fs::directory_entry& e : it) {
    const std::string name = e.path().filename().string();
    if (skip.count(name)) continue;
    // Staging folders inside the output folder: what killed runs of earlier versions left.
    if (rel.empty() && name.rfind(".staging-", 0) == 0 && name.size() > 9 &&
        std::all_of(name.begin() + 9, name.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    const fs::path from = e.path();
    const fs::path to = new_dir / name;
    const fs::file_status old_status = fs::symlink_status(from, ec);
    const fs::file_status new_status = fs::symlink_status(to, ec);
    const bool old_is_dir = fs::is_directory(old_status);
    if (fs::exists(new_status)) {
      if (old_is_dir && fs::is_directory(new_status))
        keepOldFiles(from, to, shown / name, {}, kept, rel / name);
      else if (old_is_dir)
        throw OutputError("cannot replace " + (shown / name).string() +
                          ": it is a folder, and this run writes a file of that name");
      else if (fs::is_directory(new_status))
        throw OutputError("cannot replace " + (shown / name).string() +
                          ": it is a file, and this run writes a folder of that name");
      continue;  // this run's file replaces the old one
    }
    if (old_is_dir) {
      fs::create_directory(to, from, ec);
      if (ec) throw systemError("create the folder", to, ec.value());
      keepOldFiles(from, to, shown / name, {}, kept, rel / name);
    } else if (fs::is_symlink(old_status)) {
      fs::copy_symlink(from, to, ec);
      if (ec) throw systemError("keep the link", shown / name, ec.value());
    } else if (fs::is_regular_file(old_status)) {
      if (::link(from.c_str(), to.c_str()) != 0) {
        fs::copy_file(from, to, ec);  // a file system without hard links
        if (ec) throw systemError("keep", shown / name, ec.value());
      }
      kept.insert(rel / name);
    } else {
      throw OutputError("cannot keep " + (shown / name).string() +
                        ": it is neither a file, a folder nor a link");
    }
  }
}

/// Every regular file under `dir`, relative, sorted.
std::vector<fs::path> filesUnder(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && !e.is_symlink()) out.push_back(fs::relative(e.path(), dir));
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

fs::path lockFileOf(const fs::path& folder) {
  return folder.parent_path() / ("." + folder.filename().string() + ".lock");
}

std::string sha256OfFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError("cannot read the file", Location{file.string(), std::nullopt, {}});
  const std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(),
                                                                    &EVP_MD_CTX_free);
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1)
    throw Error("OpenSSL could not start a SHA-256");
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    if (in.gcount() > 0)
      EVP_DigestUpdate(ctx.get(), buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw InputError("cannot read the file", Location{file.string(), std::nullopt, {}});
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_DigestFinal_ex(ctx.get(), digest, &length);
  std::string hex;
  char byte[3];
  for (unsigned int i = 0; i < length; ++i) {
    std::snprintf(byte, sizeof byte, "%02x", digest[i]);
    hex += byte;
  }
  return hex;
}

OutputFolder::OutputFolder(const fs::path& folder, OutputFolderOptions options)
    : given_(folder), options_(std::move(options)) {
  std::error_code ec;
  const Location at{folder.string(), std::nullopt, {}};
  folder_ = fs::weakly_canonical(fs::absolute(folder, ec), ec);
  if (ec) folder_ = fs::absolute(folder).lexically_normal();
  if (folder_.filename().empty() && folder_.has_parent_path())
    folder_ = folder_.parent_path();  // a trailing slash
  if (folder_ == folder_.root_path() || folder_.filename().empty())
    throw ConfigError("cannot be an output folder: a commit replaces the whole folder", at);
  if (fs::exists(folder_, ec) && !fs::is_directory(folder_, ec))
    throw ConfigError("is a file, not a folder", at);
  const fs::path cwd = fs::weakly_canonical(fs::current_path(ec), ec);
  const fs::path inside = cwd.lexically_relative(folder_);
  if (!ec && !inside.empty() && *inside.begin() != "..")
    throw ConfigError(
        "holds the current folder, and a commit replaces the whole output folder: run from "
        "outside it or choose another output folder",
        at);

  checkWritable(folder_, {}, true);  // a file above it, a read-only file system: say so now
  const fs::path parent = folder_.parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw OutputError("cannot create the folder " + parent.string() + ": " + ec.message());

  // 1. The lock.
  lock_file_ = lockFileOf(folder_);
  lock_fd_ = ::open(lock_file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (lock_fd_ < 0) throw systemError("open the lock file", lock_file_, errno);
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    ::close(lock_fd_);
    lock_fd_ = -1;
    if (e != EWOULDBLOCK) throw systemError("lock", lock_file_, e);
    const std::string pid = holderOf(lock_file_);
    throw OutputError(folder.string() + " is being written by " +
                      (pid.empty() ? std::string("another process") : "process " + pid) +
                      "; wait for it to end or choose another output folder (its lock: " +
                      lock_file_.string() + ")");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  // Who holds it, for the message of the next one; the lock works without it (a full disk).
  if (::ftruncate(lock_fd_, 0) == 0 &&
      ::pwrite(lock_fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()))
    spdlog::debug("could not write the pid into {}", lock_file_.string());

  try {
    // 2. What killed writers left.
    recover();
    // 3. The staging folder.
    staging_ =
        parent / ("." + folder_.filename().string() + ".staging-" + std::to_string(::getpid()));
    if (::mkdir(staging_.c_str(), 0777) != 0)
      throw systemError("create the folder", staging_, errno);
    struct stat old {};
    if (::stat(folder_.c_str(), &old) == 0) ::chmod(staging_.c_str(), old.st_mode & 07777);
  } catch (...) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw;
  }
}

void OutputFolder::recover() {
  const fs::path parent = folder_.parent_path();
  const std::string base = folder_.filename().string();
  std::error_code ec;
  std::vector<fs::path> olds, stagings;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    if (isSiblingOf(name, base, "old")) olds.push_back(e.path());
    if (isSiblingOf(name, base, "staging")) stagings.push_back(e.path());
  }
  if (ec) throw OutputError("cannot read the folder " + parent.string() + ": " + ec.message());
  for (const fs::path& old : olds) {
    if (!fs::exists(folder_, ec)) {
      // A two-rename commit killed between its renames: the old folder goes back.
      if (::rename(old.c_str(), folder_.c_str()) != 0)
        throw systemError("put back the folder a killed run moved aside,", old, errno);
      spdlog::warn("put back {}, which a killed run had moved aside", given_.string());
    } else {
      removeAll(old);
    }
  }
  for (const fs::path& s : stagings) removeAll(s);
}

OutputFolder::~OutputFolder() {
  discard();
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

std::string OutputFolder::inOutputTerms(std::string text) const {
  const std::string from = staging_.string(), to = given_.string();
  if (from.empty()) return text;
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

void OutputFolder::discard() {
  if (!committed_ && !staging_.empty() && fs::exists(staging_)) removeAll(staging_);
}

std::vector<ManifestEntry> OutputFolder::commit() {
  std::error_code ec;
  const bool had_folder = fs::exists(folder_, ec);

  // 1. The old folder's other files.
  std::set<fs::path> kept;
  if (had_folder && options_.old_files == OldFiles::Keep) {
    std::set<std::string> skip = options_.never_kept;
    if (options_.manifest) skip.insert(kManifestName);
    keepOldFiles(folder_, staging_, given_, skip, kept);
  }
  commitStep(1);

  // 2. The manifest.
  std::vector<ManifestEntry> entries;
  for (const fs::path& rel : filesUnder(staging_)) {
    if (options_.manifest && rel == kManifestName) continue;
    ManifestEntry m;
    m.name = rel.generic_string();
    m.size = fs::file_size(staging_ / rel, ec);
    m.sha256 = sha256OfFile(staging_ / rel);
    m.kept = kept.count(rel) > 0;
    entries.push_back(std::move(m));
  }
  if (options_.manifest) {
    nlohmann::json files = nlohmann::json::array(), old = nlohmann::json::array();
    for (const ManifestEntry& m : entries)
      (m.kept ? old : files).push_back({{"name", m.name}, {"size", m.size}, {"sha256", m.sha256}});
    const nlohmann::json manifest{
        {"format", "cellmap-manifest/1"}, {"files", files}, {"kept", old}};
    writeFileBytes(staging_ / kManifestName, manifest.dump(2) + "\n");
  }
  commitStep(2);

  // 3. Everything new on the disk before the swap makes it visible.
  for (const ManifestEntry& m : entries)
    if (!m.kept) syncPath(staging_ / m.name);
  for (const auto& e : fs::recursive_directory_iterator(staging_))
    if (e.is_directory() && !e.is_symlink()) syncPath(e.path());
  syncPath(staging_);
  commitStep(3);

  // 4. The swap.
  const fs::path parent = folder_.parent_path();
  if (!had_folder) {
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, folder_.c_str(), RENAME_NOREPLACE) != 0 &&
        !((errno == EINVAL || errno == ENOSYS) && ::rename(staging_.c_str(), folder_.c_str()) == 0))
      throw systemError("move the new outputs into place at", given_, errno);
    committed_ = true;
    commitStep(4);
    syncPath(parent);
    return entries;
  }
  const bool try_exchange = !exchangeRefused();
  const bool exchanged = try_exchange && ::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD,
                                                     folder_.c_str(), RENAME_EXCHANGE) == 0;
  const int exchange_errno = errno;
  if (exchanged) {
    committed_ = true;
    commitStep(4);
  } else {
    // Only a file system that cannot exchange falls back to the two renames.
    if (try_exchange && exchange_errno != EINVAL && exchange_errno != ENOSYS &&
        exchange_errno != ENOTSUP)
      throw systemError("swap the new outputs in at", given_, exchange_errno);
    const fs::path old =
        parent / ("." + folder_.filename().string() + ".old-" + std::to_string(::getpid()));
    if (::rename(folder_.c_str(), old.c_str()) != 0)
      throw systemError("move the old outputs aside from", given_, errno);
    commitStep(4);
    if (::rename(staging_.c_str(), folder_.c_str()) != 0) {
      const int e = errno;
      if (::rename(old.c_str(), folder_.c_str()) != 0)
        spdlog::warn("the earlier outputs are in {}; the next run puts them back", old.string());
      throw systemError("move the new outputs into place at", given_, e);
    }
    committed_ = true;
    commitStep(5);
    staging_ = old;  // what is left to remove
  }
  syncPath(parent);

  // 5. The old folder.
  removeAll(staging_);
  commitStep(6);
  return entries;
}

}  // namespace cellmap
