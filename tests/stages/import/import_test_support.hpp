#pragma once
/// Helpers of the importer tests: import into a temporary folder and load the result with the
/// existing profiles.load code, and catch an import's error message.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "pipeline/core/error.hpp"
#include "stages/import/import.hpp"
#include "stages/profiles/load.hpp"
#include "tests/support/test_support.hpp"

namespace cellmap::import::test {

using cellmap::test::TempDir;
using cellmap::test::writeFile;

/// A request to import `inputs` in `format` into `output`, every other option at its default.
inline ImportRequest requestFor(Format format, std::vector<std::filesystem::path> inputs,
                                std::filesystem::path output) {
  ImportRequest r;
  r.format = format;
  r.inputs = std::move(inputs);
  r.output = std::move(output);
  return r;
}

/// Imports and loads the written folder back as a dataset (readDataset + loadDataset).
inline LoadResult importAndLoad(const ImportRequest& request, const LoadOptions& options = {}) {
  (void)importRecording(request);
  return loadDataset(readDataset(request.output), options);
}

/// Whether `text` contains `part`.
inline bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// The message of the cellmap::Error that f throws, or "" (and a test failure) if it throws none.
template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const cellmap::Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a cellmap::Error";
  return {};
}

/// Base64 of bytes (for writing SICK JSON test files).
inline std::string base64(const std::vector<std::uint8_t>& bytes) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned n = bytes[i] << 16 | (i + 1 < bytes.size() ? bytes[i + 1] << 8 : 0) |
                       (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += alphabet[n >> 18 & 63];
    out += alphabet[n >> 12 & 63];
    out += i + 1 < bytes.size() ? alphabet[n >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? alphabet[n & 63] : '=';
  }
  return out;
}

}  // namespace cellmap::import::test
