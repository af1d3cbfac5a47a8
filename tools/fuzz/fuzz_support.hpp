#pragma once
/// What every fuzz target shares (tools/fuzz/README.md): the input as a file for readers that take
/// a path, and the one rule of the harness — a reader may refuse an input with a cellmap::Error
/// (the one-line message a user sees), and must do nothing else: any other exception, a crash, a
/// leak, a sanitizer report, more than 2 GB or more than 10 s is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "pipeline/core/error.hpp"

namespace cellmap::fuzz {

/// The bytes as a string.
inline std::string bytes(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// A folder of this process's own under $TMPDIR (or /tmp), made once, removed at exit.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::filesystem::path d =
        std::filesystem::path(tmp ? tmp : "/tmp") / ("cellmap-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch(), ec);
    });
    return d;
  }();
  return dir;
}

/// Writes the bytes to `name` in the scratch folder (overwriting the previous input) and returns
/// its path: for readers that take a file.
inline std::filesystem::path asFile(std::string_view content, const std::string& name) {
  const auto path = scratch() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  return path;
}

/// Runs `read`; a cellmap::Error is the reader refusing the input, which is what it should do.
/// Every other exception escapes, and libFuzzer reports it as a crash (std::terminate).
template <typename Read>
void refusalsAllowed(Read&& read) {
  try {
    read();
  } catch (const cellmap::Error&) {
  }
}

}  // namespace cellmap::fuzz
