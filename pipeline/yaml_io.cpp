#include "pipeline/yaml_io.hpp"

#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "pipeline/core/file_status.hpp"
#include "pipeline/core/units.hpp"
#include "pipeline/io/file_bytes.hpp"

namespace cellmap {

YamlNode::YamlNode(YAML::Node node, std::string file, std::string key)
    : node_(std::move(node)), file_(std::move(file)), key_(std::move(key)) {}

namespace {

Location lineOf(const std::string& file, int line) { return Location{file, line, {}}; }

/// The YAML text parsed, its bytes checked before and its tree after.
YAML::Node parseChecked(const std::string& text, const std::string& file) {
  checkYamlText(text, file);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(
        "not valid YAML: " + e.msg,
        Location{file, e.mark.line >= 0 ? std::optional<int>(e.mark.line + 1) : std::nullopt, {}});
  }
  checkYamlTree(root, file);
  return root;
}

bool isBlank(std::string_view line) {
  return line.find_first_not_of(" \t\r") == std::string_view::npos;
}

/// A line's last token (before a comment) is a block scalar's indicator: `|`, `>-`, `|2+`.
bool endsWithBlockIndicator(std::string_view rest) {
  const auto end = rest.find_last_not_of(" \t\r");
  if (end == std::string_view::npos) return false;
  std::size_t start = end;
  while (start > 0 && rest[start - 1] != ' ' && rest[start - 1] != '\t') --start;
  const std::string_view token = rest.substr(start, end + 1 - start);
  if (token.empty() || (token[0] != '|' && token[0] != '>')) return false;
  return token.find_first_not_of("+-0123456789", 1) == std::string_view::npos;
}

}  // namespace

void checkYamlText(std::string_view text, const std::string& file) {
  if (text.size() > kMaxYamlBytes)
    throw InputError("is " + std::to_string(text.size()) +
                         " bytes; cellmap reads a YAML file of at most " +
                         std::to_string(kMaxYamlBytes) + " bytes",
                     Location{file, std::nullopt, {}});
  int line = 1;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') {
      ++line;
    } else if ((c < 0x20 && c != '\t' && c != '\r') || c == 0x7F) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02X", c);
      throw InputError(std::string("holds the control character ") + hex +
                           (c == 0 ? " (NUL)" : "") + "; a YAML file is text",
                       lineOf(file, line));
    }
  }
  // Nesting, estimated without parsing: block levels by indentation and `- ` items, flow levels
  // by brackets outside quotes and comments. yaml-cpp recurses once per level.
  std::vector<std::size_t> indents;  // the open block levels' columns
  int flow = 0;
  char quote = 0;
  std::optional<std::size_t> block_scalar;  // the indentation its content lies beyond
  line = 0;
  for (std::size_t at = 0; at <= text.size();) {
    const std::size_t eol = std::min(text.find('\n', at), text.size());
    const std::string_view row = text.substr(at, eol - at);
    at = eol + 1;
    ++line;
    const std::size_t indent = std::min(row.find_first_not_of(' '), row.size());
    if (block_scalar) {
      if (isBlank(row) || indent > *block_scalar) continue;
      block_scalar.reset();
    }
    std::size_t pos = 0;
    if (flow == 0 && quote == 0) {
      if (isBlank(row) || row[indent] == '#' || row[indent] == '%' ||
          row.substr(indent, 3) == "---" || row.substr(indent, 3) == "...")
        continue;
      while (!indents.empty() && indents.back() >= indent) indents.pop_back();
      pos = indent;
      while (pos < row.size() && (row[pos] == '-' || row[pos] == '?') &&
             (pos + 1 == row.size() || row[pos + 1] == ' ')) {
        indents.push_back(pos);
        pos = std::min(row.find_first_not_of(' ', pos + 1), row.size());
      }
      if (pos < row.size() && row[pos] != '#') indents.push_back(pos);
    }
    for (std::size_t i = pos; i < row.size(); ++i) {
      const char c = row[i];
      if (quote != 0) {
        if (quote == '"' && c == '\\') {
          ++i;
        } else if (c == quote) {
          if (quote == '\'' && i + 1 < row.size() && row[i + 1] == '\'') {
            ++i;
          } else {
            quote = 0;
          }
        }
        continue;
      }
      const bool token_start =
          i == 0 || std::string_view(" \t[{,:").find(row[i - 1]) != std::string_view::npos;
      if (c == '#' && (i == 0 || row[i - 1] == ' ' || row[i - 1] == '\t')) break;
      if ((c == '"' || c == '\'') && token_start) {
        quote = c;
      } else if (c == '[' || c == '{') {
        ++flow;
      } else if ((c == ']' || c == '}') && flow > 0) {
        --flow;
      }
      if (indents.size() + static_cast<std::size_t>(flow) > kMaxYamlDepth)
        throw InputError("maps and lists nest deeper than " + std::to_string(kMaxYamlDepth) +
                             " levels; cellmap reads YAML nested at most that deep",
                         lineOf(file, line));
    }
    if (indents.size() > kMaxYamlDepth)
      throw InputError("maps and lists nest deeper than " + std::to_string(kMaxYamlDepth) +
                           " levels; cellmap reads YAML nested at most that deep",
                       lineOf(file, line));
    if (flow == 0 && quote == 0 && endsWithBlockIndicator(row.substr(pos))) block_scalar = indent;
  }
}

void checkYamlTree(const YAML::Node& root, const std::string& file) {
  // Depth first, so that an endless tree (an alias inside its own anchor) reaches the depth
  // bound after a few hundred nodes rather than the node bound after millions.
  std::vector<std::pair<YAML::Node, int>> todo{{root, 0}};
  std::size_t nodes = 0;
  while (!todo.empty()) {
    const auto [node, depth] = todo.back();
    todo.pop_back();
    if (++nodes > kMaxYamlNodes)
      throw InputError("holds more than " + std::to_string(kMaxYamlNodes) +
                           " YAML nodes (counting each use of an alias); cellmap reads fewer",
                       Location{file, std::nullopt, {}});
    if (depth > kMaxYamlExpandedDepth)
      throw InputError("maps and lists nest deeper than " + std::to_string(kMaxYamlExpandedDepth) +
                           " levels with the aliases expanded (an alias inside the list or map "
                           "of its own anchor never ends)",
                       lineOf(file, node.Mark().line + 1));
    if (node.IsMap()) {
      for (const auto& kv : node) {
        if (!kv.first.IsScalar())
          throw InputError("a key must be a plain name, not a list or a map",
                           lineOf(file, kv.first.Mark().line + 1));
        todo.emplace_back(kv.second, depth + 1);
      }
    } else if (node.IsSequence()) {
      for (const auto& element : node) todo.emplace_back(element, depth + 1);
    }
  }
}

YamlNode YamlNode::loadFile(const std::filesystem::path& path) {
  if (!pathExists(path))
    throw InputError("file does not exist", Location{path.string(), std::nullopt, {}});
  if (!isRegularFile(path))
    throw InputError("is not a file (a YAML file was expected here)",
                     Location{path.string(), std::nullopt, {}});
  const std::string text = io::readFileBytes(path, "YAML file", kMaxYamlBytes);
  return YamlNode(parseChecked(text, path.string()), path.string());
}

YamlNode YamlNode::loadText(const std::string& text, const std::string& file) {
  return YamlNode(parseChecked(text, file), file);
}

Location YamlNode::where() const {
  Location at{file_, std::nullopt, key_};
  if (node_.IsDefined() && node_.Mark().line >= 0) at.line = node_.Mark().line + 1;
  return at;
}

void YamlNode::fail(const std::string& message) const { throw InputError(message, where()); }

bool YamlNode::has(const std::string& name) const {
  return node_.IsMap() && node_[name].IsDefined();
}

YamlNode YamlNode::operator[](const std::string& name) const {
  if (!node_.IsMap()) fail("expected a map with key '" + name + "'");
  const YAML::Node child = node_[name];
  const std::string child_key = key_.empty() ? name : key_ + "." + name;
  if (!child.IsDefined()) fail("missing key '" + name + "'");
  return YamlNode(child, file_, child_key);
}

YamlNode YamlNode::operator[](std::size_t i) const {
  if (!node_.IsSequence()) fail("expected a list");
  if (i >= node_.size()) fail("list has no element " + std::to_string(i));
  return YamlNode(node_[i], file_, key_ + "[" + std::to_string(i) + "]");
}

std::size_t YamlNode::size() const {
  if (!node_.IsSequence() && !node_.IsMap()) fail("expected a list");
  return node_.size();
}

std::vector<std::string> YamlNode::keys() const {
  if (!node_.IsMap()) fail("expected a map");
  checkPlainUniqueKeys(*this);
  std::vector<std::string> out;
  for (const auto& kv : node_) out.push_back(kv.first.as<std::string>());
  return out;
}

void checkPlainUniqueKeys(const YamlNode& map, const std::string& label) {
  std::vector<std::pair<std::string, int>> seen;
  for (const auto& kv : map.raw()) {
    const int line = kv.first.Mark().line + 1;
    const std::string prefix = label.empty() ? map.key() : label;
    if (!kv.first.IsScalar())
      throw InputError("a key must be a plain name", Location{map.file(), line, prefix});
    const std::string name = kv.first.Scalar();
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    for (const auto& [other, other_line] : seen)
      if (other == name)
        throw InputError(
            "appears twice (first on line " + std::to_string(other_line) + "); say it once",
            Location{map.file(), line, key});
    seen.emplace_back(name, line);
  }
}

void YamlNode::expectOnlyKeys(const std::vector<std::string>& allowed) const {
  if (!node_.IsMap()) fail("expected a map");
  checkPlainUniqueKeys(*this);
  for (const auto& kv : node_) {
    const auto name = kv.first.as<std::string>();
    bool known = false;
    for (const auto& a : allowed) known = known || a == name;
    if (known) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    Location at{file_, kv.first.Mark().line + 1, key_.empty() ? name : key_ + "." + name};
    throw InputError("unknown key; expected one of: " + list, at);
  }
}

std::string YamlNode::asString() const {
  if (!node_.IsScalar()) fail("expected a text value");
  return node_.Scalar();
}

double YamlNode::asDouble() const {
  if (!node_.IsScalar()) fail("expected a number");
  std::istringstream in(node_.Scalar());
  double v = 0;
  in >> v;
  if (in.fail() || !in.eof() || !std::isfinite(v))
    fail("expected a finite number, got '" + node_.Scalar() + "'");
  return v;
}

long long YamlNode::asInt() const {
  if (!node_.IsScalar()) fail("expected an integer");
  std::istringstream in(node_.Scalar());
  long long v = 0;
  in >> v;
  if (in.fail() || !in.eof()) fail("expected an integer, got '" + node_.Scalar() + "'");
  return v;
}

bool YamlNode::asBool() const {
  if (!node_.IsScalar()) fail("expected true or false");
  const auto& s = node_.Scalar();
  if (s == "true" || s == "True" || s == "yes") return true;
  if (s == "false" || s == "False" || s == "no") return false;
  fail("expected true or false, got '" + s + "'");
}

double YamlNode::asLength(const std::string& default_unit) const {
  if (!node_.IsScalar()) fail("expected a length");
  if (default_unit.empty() && isBareNumber(node_.Scalar()))
    fail(bareNumberHint(node_.Scalar(), Quantity::Length));
  const auto v = parseQuantity(node_.Scalar(), Quantity::Length, default_unit);
  if (!v)
    fail("expected a length (a number, or a number with one of " + unitNames(Quantity::Length) +
         "), got '" + node_.Scalar() + "'");
  return *v;
}

double YamlNode::asAngle(const std::string& default_unit) const {
  if (!node_.IsScalar()) fail("expected an angle");
  if (default_unit.empty() && isBareNumber(node_.Scalar()))
    fail(bareNumberHint(node_.Scalar(), Quantity::Angle));
  const auto v = parseQuantity(node_.Scalar(), Quantity::Angle, default_unit);
  if (!v)
    fail("expected an angle (a number, or a number with one of " + unitNames(Quantity::Angle) +
         "), got '" + node_.Scalar() + "'");
  return *v;
}

std::vector<double> YamlNode::asDoubles(std::size_t n) const {
  if (!node_.IsSequence())
    fail(n ? "expected a list of " + std::to_string(n) + " numbers" : "expected a list of numbers");
  if (n && node_.size() != n)
    fail("expected " + std::to_string(n) + " numbers, got " + std::to_string(node_.size()));
  std::vector<double> out;
  for (std::size_t i = 0; i < node_.size(); ++i) out.push_back((*this)[i].asDouble());
  return out;
}

Eigen::Vector3d YamlNode::asVector3(double scale) const {
  const auto v = asDoubles(3);
  return Eigen::Vector3d(v[0], v[1], v[2]) * scale;
}

Eigen::Vector3d YamlNode::asPosition(double scale) const {
  if (!node_.IsSequence() || node_.size() != 3) fail("expected a list of 3 numbers");
  Eigen::Vector3d out;
  for (std::size_t i = 0; i < 3; ++i) {
    const YamlNode e = (*this)[i];
    // An element with its own unit ("1500 mm") means it; a bare one is in the file's unit.
    const auto with_unit = e.isScalar() && !isBareNumber(e.raw().Scalar())
                               ? parseQuantity(e.raw().Scalar(), Quantity::Length, "no unit")
                               : std::nullopt;
    out[static_cast<Eigen::Index>(i)] = with_unit ? *with_unit : e.asDouble() * scale;
  }
  return out;
}

Pose YamlNode::asPose(double scale) const {
  expectOnlyKeys({"position", "orientation"});
  const Eigen::Vector3d p = (*this)["position"].asPosition(scale);
  const auto q = (*this)["orientation"].asDoubles(4);
  try {
    return makePose(p, Eigen::Vector4d(q[0], q[1], q[2], q[3]));
  } catch (const Error& e) {
    (*this)["orientation"].fail(e.message());
  }
}

Pose readPartPose(const std::filesystem::path& file, double scale) {
  const YamlNode root = YamlNode::loadFile(file);
  if (!root.isMap()) root.fail("a part pose file must be a map with the key T_world_part");
  root.expectOnlyKeys({"T_world_part", "units"});
  // A file that declares its unit means it, whatever the caller assumed.
  if (root.has("units")) {
    const auto declared = unitScale(root["units"].asString(), Quantity::Length);
    if (!declared)
      root["units"].fail("expected a length unit (" + unitNames(Quantity::Length) + ")");
    scale = *declared;
  }
  return root["T_world_part"].asPose(scale);
}

void emitPose(YAML::Emitter& out, const Pose& T, double scale) {
  const Eigen::Vector3d p = T.translation() / scale;
  const Eigen::Vector4d q = quaternionXYZW(T);
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "position" << YAML::Value << YAML::Flow << YAML::BeginSeq << p.x() << p.y()
      << p.z() << YAML::EndSeq;
  out << YAML::Key << "orientation" << YAML::Value << YAML::Flow << YAML::BeginSeq << q[0] << q[1]
      << q[2] << q[3] << YAML::EndSeq;
  out << YAML::EndMap;
}

}  // namespace cellmap
