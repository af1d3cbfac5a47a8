#pragma once
/// JSON input files (SICK height maps, RobCalibrator poses and calibrations) read with errors that
/// name the file and the key path ("[0].data.Data.Width").
#include <nlohmann/json.hpp>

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

/// Parses a JSON file; a syntax error names the file and its line.
[[nodiscard]] nlohmann::json readJsonFile(const std::filesystem::path& path);

}  // namespace cellmap::import
