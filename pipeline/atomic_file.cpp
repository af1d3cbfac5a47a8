#include "pipeline/atomic_file.hpp"

#include <unistd.h>
#include <atomic>
#include <cctype>
#include <fstream>
#include <system_error>

#include "pipeline/core/error.hpp"

namespace cellmap {

void writeAtomically(const std::filesystem::path& target,
                     const std::function<bool(const std::filesystem::path& tmp)>& write) {
  namespace fs = std::filesystem;
  static std::atomic<unsigned> counter{0};
  const Location at{target.string(), std::nullopt, {}};
  std::error_code ec;
  if (target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec)
      throw Error("cannot create folder " + target.parent_path().string() + ": " + ec.message(),
                  at);
  }
  // Keep the extension last: some writers (PCL, OctoMap) pick the format from it.
  const fs::path tmp =
      target.parent_path() / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) +
                              "_" + std::to_string(counter++) + target.extension().string());
  bool ok = false;
  std::string why;
  try {
    ok = write(tmp);
    if (!ok) why = "the writer reported failure";
  } catch (const std::exception& e) {
    why = e.what();
  }
  if (ok && !fs::exists(tmp)) {
    ok = false;
    why = "the writer produced no file";
  }
  if (!ok) {
    fs::remove(tmp, ec);
    throw Error("could not write: " + why, at);
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error("could not move the finished file into place: " + ec.message(), at);
  }
}

std::string lowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

void writeTextAtomically(const std::filesystem::path& target, const std::string& text) {
  writeAtomically(target, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    return static_cast<bool>(out);
  });
}

}  // namespace cellmap
