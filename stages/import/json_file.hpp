#pragma once
/// JSON input files (SICK height maps, RobCalibrator poses and calibrations) read with errors that
/// name the file and the key path ("[0].data.Data.Width").
#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <string>

namespace cellmap::import {

/// A JSON value with the file it came from and its key path.
class JsonAt {
 public:
  JsonAt(const nlohmann::json& value, std::string file, std::string key)
      : value_(&value), file_(std::move(file)), key_(std::move(key)) {}

  [[nodiscard]] const nlohmann::json& value() const { return *value_; }
  [[nodiscard]] const std::string& key() const { return key_; }
  [[nodiscard]] const std::string& file() const { return file_; }

  /// The member of an object; throws if this is not an object or lacks it.
  [[nodiscard]] JsonAt operator[](const std::string& name) const;
  /// The element of an array; throws if this is not an array or too short.
  [[nodiscard]] JsonAt operator[](std::size_t i) const;
  [[nodiscard]] bool has(const std::string& name) const;
  [[nodiscard]] std::size_t arraySize() const;  ///< throws if not an array

  [[nodiscard]] double number() const;  ///< a finite number
  [[nodiscard]] long long integer() const;
  [[nodiscard]] std::string string() const;

  [[noreturn]] void fail(const std::string& message) const;

 private:
  const nlohmann::json* value_;
  std::string file_;
  std::string key_;
};

/// The largest JSON file read (a SICK height map of --max-points pixels in base64 is ~110 MB).
inline constexpr std::uintmax_t kMaxJsonBytes = std::uintmax_t{512} << 20;
/// The deepest nesting of a JSON file read.
inline constexpr int kMaxJsonDepth = 64;

/// Parses a JSON file; a syntax error names the file and its line; larger than kMaxJsonBytes or
/// nested deeper than kMaxJsonDepth is refused.
[[nodiscard]] nlohmann::json readJsonFile(const std::filesystem::path& path);

}  // namespace cellmap::import
