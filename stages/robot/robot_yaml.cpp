#include "stages/robot/robot_yaml.hpp"

#include <sstream>

#include "pipeline/core/file_status.hpp"
#include "pipeline/yaml_io.hpp"
#include "stages/robot/convex_mesh.hpp"
#include "stages/robot/urdf_chain.hpp"

namespace cellmap::robot {

namespace {

namespace fs = std::filesystem;

/// The units the file declares for its bare numbers: `units` (lengths: positions, sizes and
/// scalars) and `angle_units`. Without them positions and sizes are m, and every scalar length
/// and every angle carries its own unit (README "Units").
struct Declared {
  std::string length;  ///< "" (undeclared), "m" or "mm"
  std::string angle;   ///< "" (undeclared), "rad" or "deg"
  [[nodiscard]] double positionScale() const { return length == "mm" ? 1e-3 : 1.0; }
};

/// {position: [x, y, z], orientation: [qx, qy, qz, qw]} with the orientation optional.
Pose readPose(const YamlNode& node, const Declared& u) {
  if (node.has("orientation")) return node.asPose(u.positionScale());
  node.expectOnlyKeys({"position", "orientation"});
  Pose T = Pose::Identity();
  T.translation() = node["position"].asPosition(u.positionScale());
  return T;
}

double positiveLength(const YamlNode& node, const Declared& u) {
  const double v = node.asLength(u.length);
  if (!(v > 0.0)) node.fail("must be > 0");
  return v;
}

collision::Shape readShape(const YamlNode& node, const Declared& u) {
  const std::string type = node["type"].asString();
  collision::Shape shape;
  if (node.has("pose")) shape.pose = readPose(node["pose"], u);
  if (type == "sphere") {
    node.expectOnlyKeys({"type", "radius", "pose"});
    shape.geometry = collision::Sphere{positiveLength(node["radius"], u)};
  } else if (type == "capsule") {
    node.expectOnlyKeys({"type", "radius", "length", "pose"});
    const double length = node["length"].asLength(u.length);
    if (length < 0.0) node["length"].fail("must be >= 0");
    shape.geometry = collision::Capsule{positiveLength(node["radius"], u), length};
  } else if (type == "box") {
    node.expectOnlyKeys({"type", "size", "pose"});
    const Eigen::Vector3d size = node["size"].asPosition(u.positionScale());
    if (!(size.minCoeff() > 0.0)) node["size"].fail("every edge must be > 0");
    shape.geometry = collision::Box{size};
  } else if (type == "cylinder") {
    node.expectOnlyKeys({"type", "radius", "length", "pose"});
    shape.geometry =
        cylinderPrism(positiveLength(node["radius"], u), positiveLength(node["length"], u));
  } else {
    node["type"].fail("expected sphere, capsule, box or cylinder, got '" + type + "'");
  }
  return shape;
}

OpwParameters readOpw(const YamlNode& node, const Declared& u) {
  node.expectOnlyKeys({"a1", "a2", "b", "c1", "c2", "c3", "c4", "offsets", "sign_corrections"});
  OpwParameters p;
  p.a1 = node["a1"].asLength(u.length);
  p.a2 = node["a2"].asLength(u.length);
  p.b = node.has("b") ? node["b"].asLength(u.length) : 0.0;
  p.c1 = node["c1"].asLength(u.length);
  p.c2 = positiveLength(node["c2"], u);
  p.c3 = node["c3"].asLength(u.length);
  p.c4 = node["c4"].asLength(u.length);
  if (node.has("offsets")) {
    const YamlNode offsets = node["offsets"];
    if (!offsets.isSequence() || offsets.size() != 6) offsets.fail("expected 6 angles");
    for (std::size_t i = 0; i < 6; ++i) p.offsets[i] = offsets[i].asAngle(u.angle);
  }
  if (node.has("sign_corrections")) {
    const auto signs = node["sign_corrections"].asDoubles(6);
    for (std::size_t i = 0; i < 6; ++i) {
      if (signs[i] != 1.0 && signs[i] != -1.0) node["sign_corrections"][i].fail("must be 1 or -1");
      p.sign_corrections[i] = static_cast<int>(signs[i]);
    }
  }
  return p;
}

fs::path besideYaml(const YamlNode& node, const fs::path& yaml) {
  const fs::path p(node.asString());
  return p.is_relative() ? yaml.parent_path() / p : p;
}

/// The home vector against the URDF's movable joints: their number and limits.
JointVector checkedHome(const std::vector<double>& values, const std::vector<Joint>& joints,
                        const Location& at) {
  if (values.size() != joints.size())
    throw ConfigError("expected " + std::to_string(joints.size()) +
                          " joint angles (the URDF chain's movable joints), got " +
                          std::to_string(values.size()),
                      at);
  JointVector q(static_cast<Eigen::Index>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    const Joint& j = joints[i];
    if (!(values[i] >= j.lower && values[i] <= j.upper)) {
      constexpr double kDeg = 180.0 / 3.14159265358979323846;
      std::ostringstream why;
      why << "joint " << i + 1 << " (" << j.name << ") at " << values[i] * kDeg
          << " deg is outside its limits [" << j.lower * kDeg << ", " << j.upper * kDeg << "] deg";
      throw ConfigError(why.str(), at);
    }
    q[static_cast<Eigen::Index>(i)] = values[i];
  }
  return q;
}

struct Parsed {
  fs::path urdf;
  std::string base_link, tip_link;
  RobotDescription extra;  ///< base, tool, kinematics, ignore pairs
  std::optional<fs::path> tool_mesh;
  std::vector<double> home;  ///< as written (rad), checked against the URDF's joints after
  std::optional<Location> home_at, kinematics_at, ignore_at, tool_mesh_at, base_link_at,
      tip_link_at;
};

Parsed parse(const fs::path& file) {
  const YamlNode root = YamlNode::loadFile(file);
  root.expectOnlyKeys({"urdf", "units", "angle_units", "base", "base_link", "tip_link", "tool",
                       "kinematics", "self_collision", "home"});
  Parsed out;
  Declared u;
  if (root.has("units")) {
    u.length = root["units"].asString();
    if (u.length != "m" && u.length != "mm")
      root["units"].fail("expected m or mm (the unit of the file's bare lengths), got '" +
                         u.length + "'");
  }
  if (root.has("angle_units")) {
    u.angle = root["angle_units"].asString();
    if (u.angle != "rad" && u.angle != "deg")
      root["angle_units"].fail("expected rad or deg (the unit of the file's bare angles), got '" +
                               u.angle + "'");
  }
  out.urdf = besideYaml(root["urdf"], file);
  if (root.has("base")) out.extra.T_world_base = readPose(root["base"], u);
  if (root.has("base_link")) {
    out.base_link = root["base_link"].asString();
    out.base_link_at = root["base_link"].where();
  }
  if (root.has("tip_link")) {
    out.tip_link = root["tip_link"].asString();
    out.tip_link_at = root["tip_link"].where();
  }
  if (root.has("tool")) {
    const YamlNode tool = root["tool"];
    tool.expectOnlyKeys({"tcp", "shapes", "mesh"});
    if (tool.has("tcp")) out.extra.T_tip_tcp = readPose(tool["tcp"], u);
    if (tool.has("shapes")) {
      const YamlNode shapes = tool["shapes"];
      if (!shapes.isSequence()) shapes.fail("expected a list of shapes");
      for (std::size_t i = 0; i < shapes.size(); ++i)
        out.extra.tool_shapes.push_back(readShape(shapes[i], u));
    }
    if (tool.has("mesh")) {
      out.tool_mesh = besideYaml(tool["mesh"], file);
      out.tool_mesh_at = tool["mesh"].where();
    }
  }
  if (root.has("home")) {
    const YamlNode home = root["home"];
    if (!home.isSequence() || home.size() == 0)
      home.fail("expected a list of joint angles, each with its unit ([0, 0, 0, 0, 90 deg, 0])");
    for (std::size_t i = 0; i < home.size(); ++i) out.home.push_back(home[i].asAngle(u.angle));
    out.home_at = home.where();
  }
  if (root.has("kinematics")) {
    const YamlNode kinematics = root["kinematics"];
    kinematics.expectOnlyKeys({"opw"});
    out.extra.opw = readOpw(kinematics["opw"], u);
    out.kinematics_at = kinematics["opw"].where();
  }
  if (root.has("self_collision")) {
    const YamlNode self = root["self_collision"];
    self.expectOnlyKeys({"ignore"});
    const YamlNode ignore = self["ignore"];
    if (!ignore.isSequence()) ignore.fail("expected a list of [link, link] pairs");
    for (std::size_t i = 0; i < ignore.size(); ++i) {
      if (!ignore[i].isSequence() || ignore[i].size() != 2)
        ignore[i].fail("expected a pair [link, link]");
      out.extra.ignore_pairs.emplace_back(ignore[i][0].asString(), ignore[i][1].asString());
    }
    out.ignore_at = ignore.where();
  }
  return out;
}

}  // namespace

RobotModel loadRobot(const fs::path& robot_yaml) {
  Parsed parsed;
  try {
    parsed = parse(robot_yaml);
  } catch (const InputError& e) {
    throw ConfigError(e.message(), e.where());  // ROBOT.yaml is configuration
  }
  RobotDescription d;
  try {
    d = readUrdfChain(parsed.urdf, parsed.base_link, parsed.tip_link);
  } catch (const InputError& e) {
    // A link name this file gave (or should give) is this file's error.
    if (e.where().key != "base_link" && e.where().key != "tip_link") throw;
    const auto& at = e.where().key == "base_link" ? parsed.base_link_at : parsed.tip_link_at;
    throw ConfigError(e.message() + " (in " + parsed.urdf.string() + ")",
                      at ? *at : Location{robot_yaml.string(), std::nullopt, e.where().key});
  }
  d.T_world_base = parsed.extra.T_world_base;
  d.T_tip_tcp = parsed.extra.T_tip_tcp;
  d.tool_shapes = parsed.extra.tool_shapes;
  if (parsed.tool_mesh) {
    if (!isRegularFile(*parsed.tool_mesh))
      throw InputError("tool mesh " + parsed.tool_mesh->string() + " does not exist",
                       *parsed.tool_mesh_at);
    d.tool_shapes.push_back({readConvexMesh(*parsed.tool_mesh), Pose::Identity()});
  }
  if (parsed.home_at) d.home = checkedHome(parsed.home, d.joints, *parsed.home_at);
  d.opw = parsed.extra.opw;
  d.ignore_pairs = parsed.extra.ignore_pairs;
  for (const auto& [a, b] : d.ignore_pairs)
    for (const auto& name : {a, b}) {
      bool known = name == kToolLink;
      for (const auto& link : d.links) known = known || link.name == name;
      if (!known)
        throw ConfigError("no link named '" + name + "' in " + parsed.urdf.string() +
                              " (the tool is '" + kToolLink + "')",
                          *parsed.ignore_at);
    }
  try {
    RobotModel model(std::move(d));
    if (model.opw()) {
      const auto [m, rad] = model.opwAgreement();
      if (m > 1e-6 || rad > 1e-6) {
        std::ostringstream why;
        why << "the OPW parameters disagree with the URDF chain's forward kinematics by up to "
            << m * 1e3 << " mm and " << rad * 180.0 / 3.14159265358979323846
            << " deg over 64 joint vectors; check a2's sign, the offsets and sign_corrections";
        throw ConfigError(why.str(), *parsed.kinematics_at);
      }
    }
    return model;
  } catch (const ConfigError&) {
    throw;
  } catch (const Error& e) {
    throw ConfigError(e.message(), Location{robot_yaml.string(), std::nullopt, {}});
  }
}

}  // namespace cellmap::robot
