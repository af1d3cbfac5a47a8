#pragma once
/// Typed stage configs, read from YAML with hard errors (STYLE 4-7).
///
/// A stage's config is a plain struct with defaults whose `visit(FieldVisitor&)` names every key
/// once, with its type, unit, range and one line of doc. The same `visit` serves four visitors:
/// the reader (YAML -> struct, unknown keys and wrong types are errors with file:line and key),
/// the describer (`cellmap stages`), the dumper (the config a stage ran with, into report.json),
/// and nothing else — so the documentation can never drift from the code.
/// Cross-field rules go into an optional `void check(ConfigCheck&) const`.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "pipeline/yaml_io.hpp"

namespace cellmap {

/// An allowed interval for a number.
struct Range {
  std::optional<double> min, max;
  bool min_open = false, max_open = false;

  [[nodiscard]] static Range positive() { return {0.0, std::nullopt, true, false}; }
  [[nodiscard]] static Range nonNegative() { return {0.0, std::nullopt, false, false}; }
  [[nodiscard]] static Range atLeast(double v) { return {v, std::nullopt, false, false}; }
  [[nodiscard]] static Range closed(double a, double b) { return {a, b, false, false}; }
  [[nodiscard]] static Range open(double a, double b) { return {a, b, true, true}; }
  [[nodiscard]] bool contains(double v) const;
  [[nodiscard]] bool any() const { return !min && !max; }
  /// "must be > 0", "must be in [0, 1]"; `scale`/`unit` show lengths in the user's unit.
  [[nodiscard]] std::string describe(double scale = 1.0, const std::string& unit = "") const;
};

/// The one interface every config visitor implements. Lengths are stored in metres and angles
/// in radians; the YAML may give a unit ("1 mm", "10 deg").
class FieldVisitor {
 public:
  virtual ~FieldVisitor() = default;
  virtual void flag(const char* key, bool& value, const char* doc) = 0;
  virtual void integer(const char* key, int& value, const char* doc, Range range = {}) = 0;
  virtual void number(const char* key, double& value, const char* doc, Range range = {}) = 0;
  virtual void length(const char* key, double& metres, const char* doc, Range range = {}) = 0;
  virtual void angle(const char* key, double& radians, const char* doc, Range range = {}) = 0;
  virtual void text(const char* key, std::string& value, const char* doc) = 0;
  virtual void choice(const char* key, std::string& value, const std::vector<std::string>& options,
                      const char* doc) = 0;
  /// A file or folder; relative paths are taken relative to the config file.
  virtual void path(const char* key, std::filesystem::path& value, const char* doc) = 0;
  /// A file the stage reads: a path that, when given, must name a readable regular file when the
  /// config is read — before any stage runs (the reader checks; the others see a path).
  virtual void inputFile(const char* key, std::filesystem::path& value, const char* doc) {
    path(key, value, doc);
  }
  /// A point or extent: three lengths.
  virtual void point(const char* key, Eigen::Vector3d& metres, const char* doc) = 0;
  virtual void textList(const char* key, std::vector<std::string>& value, const char* doc) = 0;
  /// A list of lengths (m, or each with a unit: [70 mm, 140 mm]).
  virtual void lengthList(const char* key, std::vector<double>& metres, const char* doc,
                          Range each = {}) = 0;
};

/// Declares every FieldVisitor method as an override (the reader, describer and dumper).
#define CELLMAP_FIELD_VISITOR_OVERRIDES                                                      \
  void flag(const char* key, bool& value, const char* doc) override;                         \
  void integer(const char* key, int& value, const char* doc, Range range) override;          \
  void number(const char* key, double& value, const char* doc, Range range) override;        \
  void length(const char* key, double& metres, const char* doc, Range range) override;       \
  void angle(const char* key, double& radians, const char* doc, Range range) override;       \
  void text(const char* key, std::string& value, const char* doc) override;                  \
  void choice(const char* key, std::string& value, const std::vector<std::string>& options,  \
              const char* doc) override;                                                     \
  void path(const char* key, std::filesystem::path& value, const char* doc) override;        \
  void point(const char* key, Eigen::Vector3d& metres, const char* doc) override;            \
  void textList(const char* key, std::vector<std::string>& value, const char* doc) override; \
  void lengthList(const char* key, std::vector<double>& metres, const char* doc, Range each) \
      override;

/// Where a config value came from: the YAML file's line, or a --set override.
class ConfigSource {
 public:
  ConfigSource() = default;
  explicit ConfigSource(std::string file) : file_(std::move(file)) {}
  [[nodiscard]] const std::string& file() const { return file_; }
  /// Records that `key_path` (e.g. "stages[3].leaf_size") was set by `--set text`.
  void addOverride(const std::string& key_path, const std::string& text);
  [[nodiscard]] const std::string* overrideOf(const std::string& key_path) const;

 private:
  std::string file_;
  std::map<std::string, std::string> overrides_;
};

/// Cross-field rules: `c.require(min.x() < max.x(), "max", "must be above min in x")`.
class ConfigCheck {
 public:
  virtual ~ConfigCheck() = default;
  virtual void require(bool ok, const char* key, const std::string& message) = 0;
};

/// Runs an algorithm options struct's own `validate()` (which throws ConfigError with the member's
/// key) and reports its complaint at that key of the config.
template <class Options>
void checkOptions(ConfigCheck& check, const Options& options) {
  try {
    options.validate();
  } catch (const ConfigError& e) {
    check.require(false, e.where().key.c_str(), e.message());
  }
}

/// The same, for options whose members a config names differently: `config_key` maps the key
/// validate() names (e.g. "icp.huber_delta_m") to the config's (e.g. "huber").
template <class Options, class KeyMap>
void checkOptions(ConfigCheck& check, const Options& options, const KeyMap& config_key) {
  try {
    options.validate();
  } catch (const ConfigError& e) {
    const std::string key = config_key(e.where().key);
    check.require(false, key.c_str(), e.message());
  }
}

/// One key of a config, as `cellmap stages` lists it.
struct FieldInfo {
  std::string key;
  std::string type;  ///< "length", "number", "choice (a|b)", ...
  nlohmann::json default_value;
  std::string range;  ///< "> 0", "" for none
  std::string doc;
};

namespace detail {
template <class T, class = void>
struct HasCheck : std::false_type {};
template <class T>
struct HasCheck<T,
                std::void_t<decltype(std::declval<const T&>().check(std::declval<ConfigCheck&>()))>>
    : std::true_type {};
}  // namespace detail

/// Reads a config map. `label` prefixes every key in errors, e.g. "stages[3] (filter.voxel_grid)";
/// `key_prefix` is the key path used for --set lookups, e.g. "stages[3]".
class ConfigReader final : public FieldVisitor {
 public:
  ConfigReader(YamlNode map, const ConfigSource& source, std::string label, std::string key_prefix,
               std::filesystem::path base_dir, std::vector<std::string> ignore_keys = {});

  CELLMAP_FIELD_VISITOR_OVERRIDES
  void inputFile(const char* key, std::filesystem::path& value, const char* doc) override;

  /// Throws for the first key in the map that no visit consumed, listing the known keys.
  void finish() const;
  /// Throws ConfigError located at `key` (its line, or the --set that gave it).
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  [[nodiscard]] Location where(const std::string& key) const;

 private:
  [[nodiscard]] std::optional<YamlNode> child(const char* key);
  [[nodiscard]] bool fromOverride(const std::string& key) const;

  YamlNode map_;
  const ConfigSource& source_;
  std::string label_;
  std::string key_prefix_;
  std::filesystem::path base_dir_;
  std::vector<std::string> known_;
  std::vector<std::string> ignore_;
};

/// Reads a whole config struct: visit, unknown keys, then check().
template <class Config>
[[nodiscard]] Config readConfig(ConfigReader& reader) {
  Config config;
  config.visit(reader);
  reader.finish();
  if constexpr (detail::HasCheck<Config>::value) {
    struct Checker final : ConfigCheck {
      explicit Checker(const ConfigReader& r) : reader(r) {}
      void require(bool ok, const char* key, const std::string& message) override {
        if (!ok) reader.fail(key, message);
      }
      const ConfigReader& reader;
    } checker(reader);
    config.check(checker);
  }
  return config;
}

/// Every key of a config with its default (from a default-constructed struct).
template <class Config>
[[nodiscard]] std::vector<FieldInfo> describeConfig();

/// A config's values as JSON (lengths in m, angles in rad, paths as resolved).
template <class Config>
[[nodiscard]] nlohmann::json dumpConfig(const Config& config);

class ConfigDescriber final : public FieldVisitor {
 public:
  CELLMAP_FIELD_VISITOR_OVERRIDES
  std::vector<FieldInfo> fields;
};

class ConfigDumper final : public FieldVisitor {
 public:
  CELLMAP_FIELD_VISITOR_OVERRIDES
  nlohmann::json values = nlohmann::json::object();
};

template <class Config>
std::vector<FieldInfo> describeConfig() {
  Config config;
  ConfigDescriber d;
  config.visit(d);
  return d.fields;
}

template <class Config>
nlohmann::json dumpConfig(const Config& config) {
  Config copy = config;
  ConfigDumper d;
  copy.visit(d);
  return d.values;
}

}  // namespace cellmap
