#include "pipeline/config.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "pipeline/core/file_status.hpp"
#include "pipeline/core/units.hpp"

namespace cellmap {

namespace {

std::string formatNumber(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

}  // namespace

bool Range::contains(double v) const {
  if (min && (min_open ? !(v > *min) : !(v >= *min))) return false;
  if (max && (max_open ? !(v < *max) : !(v <= *max))) return false;
  return true;
}

std::string Range::describe(double scale, const std::string& unit) const {
  const std::string u = unit.empty() ? "" : " " + unit;
  if (min && max)
    return std::string(min_open ? "(" : "[") + formatNumber(*min / scale) + ", " +
           formatNumber(*max / scale) + (max_open ? ")" : "]") + u;
  if (min) return std::string(min_open ? "> " : ">= ") + formatNumber(*min / scale) + u;
  if (max) return std::string(max_open ? "< " : "<= ") + formatNumber(*max / scale) + u;
  return {};
}

void ConfigSource::addOverride(const std::string& key_path, const std::string& text) {
  overrides_[key_path] = text;
}

const std::string* ConfigSource::overrideOf(const std::string& key_path) const {
  const auto it = overrides_.find(key_path);
  return it == overrides_.end() ? nullptr : &it->second;
}

// ---------------------------------------------------------------------------------------------
// Reader

ConfigReader::ConfigReader(YamlNode map, const ConfigSource& source, std::string label,
                           std::string key_prefix, std::filesystem::path base_dir,
                           std::vector<std::string> ignore_keys)
    : map_(std::move(map)),
      source_(source),
      label_(std::move(label)),
      key_prefix_(std::move(key_prefix)),
      base_dir_(std::move(base_dir)),
      ignore_(std::move(ignore_keys)) {
  if (map_.raw().IsNull())
    map_ = YamlNode(YAML::Node(YAML::NodeType::Map), map_.file(), map_.key());
  if (!map_.isMap()) {
    Location at = map_.where();
    at.key = label_;
    throw ConfigError("expected a map of keys", at);
  }
}

bool ConfigReader::fromOverride(const std::string& key) const {
  return source_.overrideOf(key_prefix_.empty() ? key : key_prefix_ + "." + key) != nullptr;
}

Location ConfigReader::where(const std::string& key) const {
  Location at;
  at.key = label_.empty() ? key : label_ + "." + key;
  const std::string full = key_prefix_.empty() ? key : key_prefix_ + "." + key;
  if (const auto* text = source_.overrideOf(full)) {
    at.file = "--set " + *text;
    return at;
  }
  at.file = source_.file();
  const YAML::Node& raw = map_.raw();
  for (const auto& kv : raw) {
    if (kv.first.as<std::string>() == key) {
      at.line = kv.first.Mark().line + 1;
      return at;
    }
  }
  if (raw.Mark().line >= 0) at.line = raw.Mark().line + 1;
  return at;
}

void ConfigReader::fail(const std::string& key, const std::string& message) const {
  throw ConfigError(message, where(key));
}

std::optional<YamlNode> ConfigReader::child(const char* key) {
  known_.emplace_back(key);
  const YAML::Node node = map_.raw()[key];
  if (!node.IsDefined()) return std::nullopt;
  // `key:` with nothing after it must not quietly mean "the default".
  if (node.IsNull()) fail(key, "has no value; give one, or remove the key to get the default");
  return YamlNode(node, source_.file(), key);
}

namespace {
std::string scalarOf(const YamlNode& n) {
  return n.isScalar() ? n.raw().Scalar() : std::string("a ") + (n.isSequence() ? "list" : "map");
}
}  // namespace

void ConfigReader::flag(const char* key, bool& value, const char*) {
  const auto n = child(key);
  if (!n) return;
  const std::string s = n->isScalar() ? n->raw().Scalar() : "";
  if (s == "true" || s == "yes" || s == "on")
    value = true;
  else if (s == "false" || s == "no" || s == "off")
    value = false;
  else
    fail(key, "expected true or false, got '" + scalarOf(*n) + "'");
}

void ConfigReader::integer(const char* key, int& value, const char*, Range range) {
  const auto n = child(key);
  if (!n) return;
  if (!n->isScalar()) fail(key, "expected an integer, got " + scalarOf(*n));
  std::istringstream in(n->raw().Scalar());
  long long v = 0;
  in >> v;
  if (in.fail() || !in.eof() || v < INT32_MIN || v > INT32_MAX)
    fail(key, "expected an integer, got '" + n->raw().Scalar() + "'");
  if (!range.contains(static_cast<double>(v)))
    fail(key, "must be " + range.describe() + ", got " + std::to_string(v));
  value = static_cast<int>(v);
}

void ConfigReader::number(const char* key, double& value, const char*, Range range) {
  const auto n = child(key);
  if (!n) return;
  if (!n->isScalar()) fail(key, "expected a number, got " + scalarOf(*n));
  std::istringstream in(n->raw().Scalar());
  double v = 0;
  in >> v;
  if (in.fail() || !in.eof() || !std::isfinite(v))
    fail(key, "expected a finite number, got '" + n->raw().Scalar() + "'");
  if (!range.contains(v)) fail(key, "must be " + range.describe() + ", got " + n->raw().Scalar());
  value = v;
}

void ConfigReader::length(const char* key, double& metres, const char*, Range range) {
  const auto n = child(key);
  if (!n) return;
  if (!n->isScalar()) fail(key, "expected a length, got " + scalarOf(*n));
  if (isBareNumber(n->raw().Scalar()))
    fail(key, bareNumberHint(n->raw().Scalar(), Quantity::Length));
  const auto v = parseQuantity(n->raw().Scalar(), Quantity::Length);
  if (!v)
    fail(key, "expected a length: a number with one of " + unitNames(Quantity::Length) +
                  " (e.g. '1 mm'), got '" + n->raw().Scalar() + "'");
  if (!range.contains(*v))
    fail(key, "must be " + range.describe(1e-3, "mm") + ", got " + n->raw().Scalar());
  metres = *v;
}

void ConfigReader::angle(const char* key, double& radians, const char*, Range range) {
  const auto n = child(key);
  if (!n) return;
  if (!n->isScalar()) fail(key, "expected an angle, got " + scalarOf(*n));
  if (isBareNumber(n->raw().Scalar()))
    fail(key, bareNumberHint(n->raw().Scalar(), Quantity::Angle));
  const auto v = parseQuantity(n->raw().Scalar(), Quantity::Angle);
  if (!v)
    fail(key, "expected an angle: a number with one of " + unitNames(Quantity::Angle) +
                  " (e.g. '10 deg'), got '" + n->raw().Scalar() + "'");
  if (!range.contains(*v))
    fail(key, "must be " + range.describe(M_PI / 180.0, "deg") + ", got " + n->raw().Scalar());
  radians = *v;
}

void ConfigReader::text(const char* key, std::string& value, const char*) {
  const auto n = child(key);
  if (!n) return;
  if (!n->isScalar()) fail(key, "expected a text value, got " + scalarOf(*n));
  value = n->raw().Scalar();
}

void ConfigReader::choice(const char* key, std::string& value,
                          const std::vector<std::string>& options, const char*) {
  const auto n = child(key);
  if (!n) return;
  const std::string s = n->isScalar() ? n->raw().Scalar() : scalarOf(*n);
  if (std::find(options.begin(), options.end(), s) == options.end())
    fail(key, "expected one of " + joined(options) + ", got '" + s + "'");
  value = s;
}

void ConfigReader::path(const char* key, std::filesystem::path& value, const char*) {
  const auto n = child(key);
  if (!n) return;
  if (!n->isScalar() || n->raw().Scalar().empty()) fail(key, "expected a path");
  std::filesystem::path p(n->raw().Scalar());
  // Paths in the file are relative to the file; a --set path is relative to where the user is.
  if (p.is_relative() && !fromOverride(key)) p = base_dir_ / p;
  value = p.lexically_normal();
}

void ConfigReader::inputFile(const char* key, std::filesystem::path& value, const char* doc) {
  if (!child(key)) return;
  path(key, value, doc);
  if (isDirectory(value)) fail(key, "is a folder, expected a file: " + value.string());
  if (!isRegularFile(value)) fail(key, "file does not exist: " + value.string());
  if (!std::ifstream(value, std::ios::binary))
    fail(key, "cannot read " + value.string() + ": " + std::strerror(errno));
}

void ConfigReader::point(const char* key, Eigen::Vector3d& metres, const char*) {
  const auto n = child(key);
  if (!n) return;
  if (!n->isSequence() || n->raw().size() != 3)
    fail(key, "expected three lengths [x, y, z], each with its unit ([0 m, 0 m, 1.5 m])");
  for (std::size_t i = 0; i < 3; ++i) {
    const YAML::Node e = n->raw()[i];
    if (e.IsScalar() && isBareNumber(e.Scalar()))
      fail(key,
           "element " + std::to_string(i) + ": " + bareNumberHint(e.Scalar(), Quantity::Length));
    const auto v = e.IsScalar() ? parseQuantity(e.Scalar(), Quantity::Length) : std::nullopt;
    if (!v)
      fail(key, "element " + std::to_string(i) + " is not a length: '" +
                    (e.IsScalar() ? e.Scalar() : std::string("?")) + "'");
    metres[static_cast<Eigen::Index>(i)] = *v;
  }
}

void ConfigReader::textList(const char* key, std::vector<std::string>& value, const char*) {
  const auto n = child(key);
  if (!n) return;
  std::vector<std::string> out;
  if (n->isScalar()) {
    out.push_back(n->raw().Scalar());
  } else if (n->isSequence()) {
    for (const auto& e : n->raw()) {
      if (!e.IsScalar()) fail(key, "expected a list of text values");
      out.push_back(e.Scalar());
    }
  } else {
    fail(key, "expected a list of text values");
  }
  value = out;
}

void ConfigReader::lengthList(const char* key, std::vector<double>& metres, const char*,
                              Range each) {
  const auto n = child(key);
  if (!n) return;
  std::vector<double> out;
  const auto parseOne = [&](const YAML::Node& e) {
    if (e.IsScalar() && isBareNumber(e.Scalar()))
      fail(key, bareNumberHint(e.Scalar(), Quantity::Length));
    const auto v = e.IsScalar() ? parseQuantity(e.Scalar(), Quantity::Length) : std::nullopt;
    if (!v)
      fail(key, "expected a list of lengths, each with its unit (e.g. [70 mm, 140 mm]), got '" +
                    (e.IsScalar() ? e.Scalar() : std::string("a nested list")) + "'");
    if (!each.contains(*v))
      fail(key, "every element must be " + each.describe(1e-3, "mm") + ", got " + e.Scalar());
    out.push_back(*v);
  };
  if (n->isScalar()) {
    parseOne(n->raw());
  } else if (n->isSequence()) {
    for (const auto& e : n->raw()) parseOne(e);
  } else {
    fail(key, "expected a list of lengths");
  }
  metres = out;
}

void ConfigReader::finish() const {
  try {
    checkPlainUniqueKeys(map_, label_);
  } catch (const InputError& e) {
    throw ConfigError(e.message(), e.where());
  }
  for (const auto& kv : map_.raw()) {
    const auto name = kv.first.as<std::string>();
    if (std::find(known_.begin(), known_.end(), name) != known_.end()) continue;
    if (std::find(ignore_.begin(), ignore_.end(), name) != ignore_.end()) continue;
    fail(name, known_.empty() ? "unknown key: this stage takes no keys"
                              : "unknown key; the keys here are: " + joined(known_));
  }
}

// ---------------------------------------------------------------------------------------------
// Describer

namespace {
FieldInfo info(const char* key, std::string type, nlohmann::json def, std::string range,
               const char* doc) {
  return FieldInfo{key, std::move(type), std::move(def), std::move(range), doc};
}
}  // namespace

void ConfigDescriber::flag(const char* key, bool& v, const char* doc) {
  fields.push_back(info(key, "bool", v, "", doc));
}
void ConfigDescriber::integer(const char* key, int& v, const char* doc, Range r) {
  fields.push_back(info(key, "integer", v, r.describe(), doc));
}
void ConfigDescriber::number(const char* key, double& v, const char* doc, Range r) {
  fields.push_back(info(key, "number", v, r.describe(), doc));
}
void ConfigDescriber::length(const char* key, double& v, const char* doc, Range r) {
  fields.push_back(info(key, "length",
                        v < 0 ? formatNumber(v) + " m" : formatNumber(v * 1e3) + " mm",
                        r.describe(1e-3, "mm"), doc));
}
void ConfigDescriber::angle(const char* key, double& v, const char* doc, Range r) {
  fields.push_back(info(key, "angle", formatNumber(v * 180.0 / M_PI) + " deg",
                        r.describe(M_PI / 180.0, "deg"), doc));
}
void ConfigDescriber::text(const char* key, std::string& v, const char* doc) {
  fields.push_back(info(key, "text", v, "", doc));
}
void ConfigDescriber::choice(const char* key, std::string& v,
                             const std::vector<std::string>& options, const char* doc) {
  std::string names;
  for (const auto& o : options) names += (names.empty() ? "" : "|") + o;
  fields.push_back(info(key, "choice " + names, v, "", doc));
}
void ConfigDescriber::path(const char* key, std::filesystem::path& v, const char* doc) {
  fields.push_back(info(key, "path", v.string(), "", doc));
}
void ConfigDescriber::point(const char* key, Eigen::Vector3d& v, const char* doc) {
  fields.push_back(info(
      key, "3 lengths",
      "[" + formatNumber(v.x()) + ", " + formatNumber(v.y()) + ", " + formatNumber(v.z()) + "] m",
      "", doc));
}
void ConfigDescriber::textList(const char* key, std::vector<std::string>& v, const char* doc) {
  fields.push_back(info(key, "list of text", v, "", doc));
}

void ConfigDescriber::lengthList(const char* key, std::vector<double>& v, const char* doc,
                                 Range r) {
  std::string def = "[";
  for (std::size_t i = 0; i < v.size(); ++i) def += (i ? ", " : "") + formatNumber(v[i] * 1e3);
  def += v.empty() ? "]" : "] mm";
  fields.push_back(info(key, "list of lengths", def, r.describe(1e-3, "mm"), doc));
}

// ---------------------------------------------------------------------------------------------
// Dumper

void ConfigDumper::flag(const char* key, bool& v, const char*) { values[key] = v; }
void ConfigDumper::integer(const char* key, int& v, const char*, Range) { values[key] = v; }
void ConfigDumper::number(const char* key, double& v, const char*, Range) { values[key] = v; }
void ConfigDumper::length(const char* key, double& v, const char*, Range) { values[key] = v; }
void ConfigDumper::angle(const char* key, double& v, const char*, Range) { values[key] = v; }
void ConfigDumper::text(const char* key, std::string& v, const char*) { values[key] = v; }
void ConfigDumper::choice(const char* key, std::string& v, const std::vector<std::string>&,
                          const char*) {
  values[key] = v;
}
void ConfigDumper::path(const char* key, std::filesystem::path& v, const char*) {
  values[key] = v.string();
}
void ConfigDumper::point(const char* key, Eigen::Vector3d& v, const char*) {
  values[key] = nlohmann::json::array({v.x(), v.y(), v.z()});
}
void ConfigDumper::textList(const char* key, std::vector<std::string>& v, const char*) {
  values[key] = v;
}

void ConfigDumper::lengthList(const char* key, std::vector<double>& v, const char*, Range) {
  values[key] = v;
}

}  // namespace cellmap
