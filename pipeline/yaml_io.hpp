#pragma once
/// Reading YAML input files (datasets, scenes, paths, poses) with errors that name the file, the
/// line and the key. Pipeline configs use pipeline/config.hpp on top of this.
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/core/error.hpp"
#include "pipeline/core/geometry.hpp"

namespace cellmap {

/// A YAML node together with the file it came from and its dotted key path, so every accessor
/// can throw an error that says where.
class YamlNode {
 public:
  YamlNode(YAML::Node node, std::string file, std::string key = {});

  /// Loads a file; throws InputError naming the file (and line for syntax errors).
  [[nodiscard]] static YamlNode loadFile(const std::filesystem::path& path);

  [[nodiscard]] const YAML::Node& raw() const { return node_; }
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] const std::string& key() const { return key_; }
  [[nodiscard]] Location where() const;  ///< file, line of this node, key

  [[nodiscard]] bool isMap() const { return node_.IsMap(); }
  [[nodiscard]] bool isSequence() const { return node_.IsSequence(); }
  [[nodiscard]] bool isScalar() const { return node_.IsScalar(); }
  [[nodiscard]] bool has(const std::string& name) const;

  /// Child of a map; throws if this is not a map or the key is missing.
  [[nodiscard]] YamlNode operator[](const std::string& name) const;
  /// Element of a sequence.
  [[nodiscard]] YamlNode operator[](std::size_t i) const;
  [[nodiscard]] std::size_t size() const;
  /// Keys of a map, in file order.
  [[nodiscard]] std::vector<std::string> keys() const;
  /// Throws naming the first key of this map that is not in `allowed`, listing the allowed ones.
  void expectOnlyKeys(const std::vector<std::string>& allowed) const;

  [[nodiscard]] std::string asString() const;
  [[nodiscard]] double asDouble() const;  ///< finite number
  [[nodiscard]] long long asInt() const;
  [[nodiscard]] bool asBool() const;
  /// A length: a number in `default_unit` (m if empty) or a string with a unit ("3.2 mm").
  [[nodiscard]] double asLength(const std::string& default_unit = "") const;
  /// An angle: radians by default, or with a unit ("10 deg").
  [[nodiscard]] double asAngle(const std::string& default_unit = "") const;
  /// A sequence of exactly n finite numbers (any n if n == 0).
  [[nodiscard]] std::vector<double> asDoubles(std::size_t n = 0) const;
  [[nodiscard]] Eigen::Vector3d asVector3(double scale = 1.0) const;
  /// {position: [x, y, z], orientation: [qx, qy, qz, qw]}; position scaled by `scale`.
  [[nodiscard]] Pose asPose(double scale = 1.0) const;

  /// Throws ConfigError/InputError at this node.
  [[noreturn]] void fail(const std::string& message) const;

 private:
  YAML::Node node_;
  std::string file_;
  std::string key_;
};

/// Throws InputError if a key of the map is not a plain name or appears twice (YAML parsers keep
/// the first and drop the second silently). `label` prefixes the key in the message.
void checkPlainUniqueKeys(const YamlNode& map, const std::string& label = {});

/// Writes a pose as {position: [...], orientation: [qx, qy, qz, qw]} into an emitter.
void emitPose(YAML::Emitter& out, const Pose& T);

}  // namespace cellmap
