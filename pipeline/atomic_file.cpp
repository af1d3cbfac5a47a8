#include "pipeline/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <system_error>

namespace cellmap {

namespace fs = std::filesystem;

OutputError systemError(const std::string& doing, const fs::path& path, int error_number) {
  return OutputError("cannot " + doing + " " + path.string() + ": " + std::strerror(error_number));
}

namespace {

/// errno values that say why an output cannot be written (rather than a writer's own bug).
bool isOutputErrno(int e) {
  switch (e) {
    case ENOSPC:
    case EDQUOT:
    case EROFS:
    case EIO:
    case EFBIG:
    case EACCES:
    case EPERM:
    case ENOTDIR:
    case EISDIR:
    case ENAMETOOLONG:
    case EMFILE:
    case ENFILE:
      return true;
    default:
      return false;
  }
}

/// write(2) until all is written; returns errno, or 0.
int writeAll(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
  return 0;
}

}  // namespace

void writeFileBytes(const fs::path& path, std::string_view bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw systemError("write", path, errno);
  int e = writeAll(fd, bytes);
  if (e == 0 && ::fsync(fd) != 0) e = errno;
  if (::close(fd) != 0 && e == 0) e = errno;
  if (e != 0) throw systemError("write", path, e);
}

void syncPath(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw systemError("flush", path, errno);
  int e = 0;
  if (::fsync(fd) != 0 && errno != EINVAL) e = errno;  // EINVAL: a file system without fsync
  ::close(fd);
  if (e != 0) throw systemError("flush", path, e);
}

std::string whyWritesFail(const fs::path& folder) {
  static std::atomic<unsigned> counter{0};
  const fs::path probe =
      folder / (".cellmap-probe" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return std::strerror(errno);
  // More than the file system says is free (up to 64 MiB): a writer that failed for want of
  // space (and may have freed what it had, as PCL's fallocate does) leaves less than that.
  std::uintmax_t budget = 1u << 20;
  struct statvfs fs_info {};
  if (::fstatvfs(fd, &fs_info) == 0)
    budget = std::min<std::uintmax_t>(
        64u << 20, static_cast<std::uintmax_t>(fs_info.f_bavail) * fs_info.f_frsize + (1u << 20));
  const std::string block(1 << 20, '\0');
  int e = 0;
  for (std::uintmax_t written = 0; e == 0 && written < budget; written += block.size())
    e = writeAll(fd, block);
  if (e == 0 && ::fsync(fd) != 0) e = errno;
  if (::close(fd) != 0 && e == 0) e = errno;
  ::unlink(probe.c_str());
  return e == 0 ? std::string() : std::strerror(e);
}

void checkWritable(const fs::path& target, const std::string& option, bool folder) {
  const Location at{{}, std::nullopt, option};
  std::error_code ec;
  if (fs::exists(target, ec)) {
    if (folder && !fs::is_directory(target, ec))
      throw ConfigError("is a file, not a folder: " + target.string(), at);
    if (!folder && fs::is_directory(target, ec))
      throw OutputError("cannot write " + target.string() + ": it is a folder", at);
  }
  // The folder the output (or, for a folder, its lock and staging folder) goes into.
  const fs::path absolute = fs::absolute(target, ec).lexically_normal();
  fs::path above =
      absolute.has_filename() ? absolute.parent_path() : absolute.parent_path().parent_path();
  while (!above.empty() && !fs::exists(above, ec) && above != above.root_path())
    above = above.parent_path();
  if (!fs::is_directory(above, ec))
    throw OutputError("cannot create " + target.string() + ": " + std::strerror(ENOTDIR) + " (" +
                          above.string() + " is a file)",
                      at);
  if (::access(above.c_str(), W_OK) != 0)
    throw OutputError("cannot write into " + above.string() + ": " + std::strerror(errno), at);
}

namespace {

/// Removes the temporaries of `target` that a killed writer left behind: files named as
/// writeAtomically names them (".<stem>.tmp<pid>_<n><ext>") whose process no longer exists. A
/// temporary of a running process (another writer of the same file) is left alone.
void removeStaleTemporaries(const fs::path& folder, const fs::path& target) {
  const std::string prefix = "." + target.stem().string() + ".tmp";
  const std::string ext = target.extension().string();
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() + ext.size() || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - ext.size(), ext.size(), ext) != 0)
      continue;
    const std::string middle =
        name.substr(prefix.size(), name.size() - prefix.size() - ext.size());  // "<pid>_<n>"
    const auto underscore = middle.find('_');
    if (underscore == 0 || underscore == std::string::npos || underscore > 9 ||
        middle.find_first_not_of("0123456789_") != std::string::npos ||
        middle.find('_', underscore + 1) != std::string::npos || underscore + 1 == middle.size())
      continue;
    const pid_t pid = static_cast<pid_t>(std::stol(middle.substr(0, underscore)));
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    std::error_code remove_ec;
    fs::remove(it->path(), remove_ec);
  }
}

}  // namespace

void writeAtomically(const fs::path& target,
                     const std::function<bool(const fs::path& tmp)>& write) {
  static std::atomic<unsigned> counter{0};
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (fs::exists(target, ec) && fs::is_directory(target, ec))
    throw OutputError("cannot write " + target.string() + ": it is a folder");
  if (target.has_parent_path()) {
    fs::create_directories(folder, ec);
    if (ec) throw OutputError("cannot create the folder " + folder.string() + ": " + ec.message());
  }
  removeStaleTemporaries(folder, target);
  // Keep the extension last: some writers (PCL, OctoMap) pick the format from it.
  const fs::path tmp =
      folder / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) + "_" +
                std::to_string(counter++) + target.extension().string());
  const auto fail = [&](const std::string& why) {
    fs::remove(tmp, ec);
    return OutputError("cannot write " + target.string() + ": " + why);
  };
  // An OutputError about the temporary is one about the target: the user never sees the former.
  const auto retarget = [&](const OutputError& e) {
    std::string message = e.message();
    for (auto at = message.find(tmp.string()); at != std::string::npos;
         at = message.find(tmp.string(), at + target.string().size()))
      message.replace(at, tmp.string().size(), target.string());
    fs::remove(tmp, ec);
    return OutputError(message, e.where());
  };
  bool ok = false;
  std::string why;
  errno = 0;
  try {
    ok = write(tmp);
  } catch (const OutputError& e) {
    throw retarget(e);
  } catch (const std::exception& e) {
    why = e.what();
  }
  if (!ok) {
    // The system's words if a call failed for a reason of the folder's (a full disk, a read-only
    // folder); the probe finds them for writers that clobber errno or never set it.
    const int saved = errno;
    std::string system = isOutputErrno(saved) ? std::strerror(saved) : whyWritesFail(folder);
    if (!system.empty()) throw fail(system);
    throw fail(why.empty() ? "the writer reported failure" : why);
  }
  if (!fs::exists(tmp, ec)) throw fail("the writer produced no file");
  try {
    syncPath(tmp);  // a full disk may show only now, when the written pages reach it
  } catch (const OutputError& e) {
    throw retarget(e);
  }
  if (::rename(tmp.c_str(), target.c_str()) != 0) {
    const int e = errno;
    fs::remove(tmp, ec);
    throw systemError("move the finished file into place at", target, e);
  }
  syncPath(folder);
}

std::string lowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

void writeTextAtomically(const fs::path& target, const std::string& text) {
  writeAtomically(target, [&](const fs::path& tmp) {
    writeFileBytes(tmp, text);
    return true;
  });
}

}  // namespace cellmap
