#include "pipeline/yaml_io.hpp"

#include <cmath>
#include <sstream>

#include "pipeline/core/units.hpp"

namespace cellmap {

YamlNode::YamlNode(YAML::Node node, std::string file, std::string key)
    : node_(std::move(node)), file_(std::move(file)), key_(std::move(key)) {}

YamlNode YamlNode::loadFile(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path))
    throw InputError("file does not exist", Location{path.string(), std::nullopt, {}});
  if (!std::filesystem::is_regular_file(path))
    throw InputError("is not a file (a YAML file was expected here)",
                     Location{path.string(), std::nullopt, {}});
  try {
    return YamlNode(YAML::LoadFile(path.string()), path.string());
  } catch (const YAML::Exception& e) {
    throw InputError("not valid YAML: " + e.msg,
                     Location{path.string(),
                              e.mark.line >= 0 ? std::optional<int>(e.mark.line + 1) : std::nullopt,
                              {}});
  }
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
  const auto v = parseQuantity(node_.Scalar(), Quantity::Length, default_unit);
  if (!v)
    fail("expected a length (a number, or a number with one of " + unitNames(Quantity::Length) +
         "), got '" + node_.Scalar() + "'");
  return *v;
}

double YamlNode::asAngle(const std::string& default_unit) const {
  if (!node_.IsScalar()) fail("expected an angle");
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

Pose YamlNode::asPose(double scale) const {
  expectOnlyKeys({"position", "orientation"});
  const Eigen::Vector3d p = (*this)["position"].asVector3(scale);
  const auto q = (*this)["orientation"].asDoubles(4);
  try {
    return makePose(p, Eigen::Vector4d(q[0], q[1], q[2], q[3]));
  } catch (const Error& e) {
    (*this)["orientation"].fail(e.message());
  }
}

void emitPose(YAML::Emitter& out, const Pose& T) {
  const Eigen::Vector3d p = T.translation();
  const Eigen::Vector4d q = quaternionXYZW(T);
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "position" << YAML::Value << YAML::Flow << YAML::BeginSeq << p.x() << p.y()
      << p.z() << YAML::EndSeq;
  out << YAML::Key << "orientation" << YAML::Value << YAML::Flow << YAML::BeginSeq << q[0] << q[1]
      << q[2] << q[3] << YAML::EndSeq;
  out << YAML::EndMap;
}

}  // namespace cellmap
