#pragma once
/// Reading YAML input files (datasets, scenes, paths, poses) with errors that name the file, the
/// line and the key. Pipeline configs use pipeline/config.hpp on top of this.
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/core/error.hpp"
#include "pipeline/core/geometry.hpp"

namespace cellmap {

/// A YAML node together with the file it came from and its dotted key path, so every accessor
/// can throw an error that says where.
class YamlNode {
 public:
  YamlNode(YAML::Node node, std::string file, std::string key = {});

  /// Loads a file; throws InputError naming the file (and line for syntax errors). The bytes are
  /// checked first (checkYamlText) and the parsed tree after (checkYamlTree), so that yaml-cpp
  /// never sees a file larger than kMaxYamlBytes, with control characters or nested deeper than
  /// kMaxYamlDepth, and no reader meets a key that is not a plain name.
  [[nodiscard]] static YamlNode loadFile(const std::filesystem::path& path);
  /// The same for YAML text that `file` names in messages (a --set value, a test's text).
  [[nodiscard]] static YamlNode loadText(const std::string& text, const std::string& file);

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
  /// A length with its unit ("3.2 mm"), or a bare number in `default_unit` where the file declares
  /// one; with no default unit a bare non-zero number is refused (units.hpp).
  [[nodiscard]] double asLength(const std::string& default_unit = "") const;
  /// An angle with its unit ("10 deg"), the same rule.
  [[nodiscard]] double asAngle(const std::string& default_unit = "") const;
  /// A sequence of exactly n finite numbers (any n if n == 0).
  [[nodiscard]] std::vector<double> asDoubles(std::size_t n = 0) const;
  [[nodiscard]] Eigen::Vector3d asVector3(double scale = 1.0) const;
  /// Three lengths [x, y, z]: each with its unit ([0 m, 0 m, 1500 mm]), or bare in the file's
  /// unit (`scale` to metres: a pose file's positions are m unless it declares `units`).
  [[nodiscard]] Eigen::Vector3d asPosition(double scale = 1.0) const;
  /// {position: [x, y, z], orientation: [qx, qy, qz, qw]}; position scaled by `scale`.
  [[nodiscard]] Pose asPose(double scale = 1.0) const;

  /// Throws ConfigError/InputError at this node.
  [[noreturn]] void fail(const std::string& message) const;

 private:
  YAML::Node node_;
  std::string file_;
  std::string key_;
};

/// The largest YAML file cellmap reads (yaml-cpp holds ~100 bytes per node of it in memory).
constexpr std::size_t kMaxYamlBytes = 8u << 20;
/// The deepest nesting of maps and lists in a YAML file cellmap reads (yaml-cpp recurses).
constexpr int kMaxYamlDepth = 64;
/// The most nodes a YAML tree may hold counting every alias's target again (`*a` repeated).
constexpr std::size_t kMaxYamlNodes = 4'000'000;
/// The deepest nesting with aliases expanded: deeper than the text allows only through aliases,
/// and without end when an alias refers to the list or map that holds it (`a: &a [*a]`).
constexpr int kMaxYamlExpandedDepth = 4 * kMaxYamlDepth;

/// Throws InputError naming `file` and the line when the text is larger than kMaxYamlBytes,
/// holds a NUL or another control character (tab, CR and LF allowed), or nests maps and lists
/// deeper than kMaxYamlDepth — before yaml-cpp parses it.
void checkYamlText(std::string_view text, const std::string& file);

/// Throws InputError naming `file` and the line of the first map key that is not a plain name
/// (`? [a, b]: 1`, `{[a]: 1}`), or when the tree holds more than kMaxYamlNodes nodes or nests
/// deeper than kMaxYamlExpandedDepth with its aliases expanded (an alias inside its own anchor's
/// list or map makes the tree endless). Walks the tree without recursion.
void checkYamlTree(const YAML::Node& root, const std::string& file);

/// Throws InputError if a key of the map is not a plain name or appears twice (YAML parsers keep
/// the first and drop the second silently). `label` prefixes the key in the message.
void checkPlainUniqueKeys(const YamlNode& map, const std::string& label = {});

/// A part pose file: a map with the one key `T_world_part: {position, orientation}` (what
/// localization writes), the position in the file's `units` (m or mm) if it declares them, else
/// scaled by `scale`. Throws InputError naming the file, line
/// and key for anything else in it, a NaN or a zero quaternion (others are normalised).
[[nodiscard]] Pose readPartPose(const std::filesystem::path& file, double scale = 1.0);

/// Writes a pose as {position: [...], orientation: [qx, qy, qz, qw]} into an emitter, the
/// position divided by `scale` (1e-3: in mm).
void emitPose(YAML::Emitter& out, const Pose& T, double scale = 1.0);

}  // namespace cellmap
