#include "tools/simulator/scene_config.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>

#include "pipeline/core/file_status.hpp"
#include "pipeline/core/units.hpp"
#include "pipeline/yaml_io.hpp"

namespace cellmap::sim {

namespace {

namespace fs = std::filesystem;

/// A name that is safe as a folder name.
void checkName(const YamlNode& node, const std::string& name) {
  bool ok = !name.empty();
  for (const char c : name)
    ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-');
  if (!ok) node.fail("expected a name of letters, digits, '_' or '-', got '" + name + "'");
}

fs::path resolve(const fs::path& base, const YamlNode& node) {
  const fs::path p(node.asString());
  return p.is_absolute() ? p : base / p;
}

MeshEntry parseMesh(const YamlNode& node, const std::string& name, const fs::path& base) {
  const std::string pose_key = "T_world_" + name;
  node.expectOnlyKeys({"file", "units", pose_key});
  MeshEntry mesh;
  mesh.name = name;
  const YamlNode file = node["file"];
  mesh.file = resolve(base, file);
  if (!isRegularFile(mesh.file)) file.fail("mesh file does not exist: " + mesh.file.string());
  if (node.has("units")) {
    const auto scale = unitScale(node["units"].asString(), Quantity::Length);
    if (!scale) node["units"].fail("expected a length unit (" + unitNames(Quantity::Length) + ")");
    mesh.scale = *scale;
  }
  if (node.has(pose_key)) mesh.T_world_mesh = node[pose_key].asPose();
  return mesh;
}

void parseSensor(const YamlNode& node, SceneConfig& scene) {
  node.expectOnlyKeys({"vendor", "model", "points_per_profile", "field_width", "standoff",
                       "measuring_range", "triangulation_angle", "baseline", "profile_rate_hz",
                       "range_noise", "dropout_start_angle", "dropout_full_angle", "outlier_rate"});
  LineLaserConfig& s = scene.sensor;
  if (node.has("vendor")) scene.sensor_vendor = node["vendor"].asString();
  if (node.has("model")) scene.sensor_model = node["model"].asString();
  if (node.has("points_per_profile")) {
    const long long n = node["points_per_profile"].asInt();
    if (n < 2 || n > 65536) node["points_per_profile"].fail("must be in 2 … 65536");
    s.points_per_profile = static_cast<std::size_t>(n);
  }
  auto length = [&](const char* key, double& v) {
    if (node.has(key)) v = node[key].asLength();
  };
  auto angle = [&](const char* key, double& v) {
    if (node.has(key)) v = node[key].asAngle();
  };
  auto number = [&](const char* key, double& v) {
    if (node.has(key)) v = node[key].asDouble();
  };
  length("field_width", s.field_width);
  length("standoff", s.standoff);
  length("measuring_range", s.measuring_range);
  angle("triangulation_angle", s.triangulation_angle);
  length("baseline", s.baseline);
  number("profile_rate_hz", s.profile_rate_hz);
  length("range_noise", s.range_noise);
  angle("dropout_start_angle", s.dropout_start_angle);
  angle("dropout_full_angle", s.dropout_full_angle);
  number("outlier_rate", s.outlier_rate);
  try {
    s.validate("sensor");
  } catch (const Error& e) {
    // Point at the offending key's line.
    const std::string key = e.where().key.substr(std::string("sensor.").size());
    if (node.has(key)) node[key].fail(e.message());
    node.fail(e.message() + " (key " + e.where().key + ", default value)");
  }
}

void parseRobot(const YamlNode& node, RobotConfig& r) {
  node.expectOnlyKeys({"T_flange_sensor", "pose_rate_hz", "time_offset", "sensor_clock_start",
                       "pass_gap", "pose_log_margin", "pose_error"});
  if (node.has("T_flange_sensor")) r.T_flange_sensor = node["T_flange_sensor"].asPose();
  auto positive = [&](const char* key, double& v, bool allow_zero) {
    if (!node.has(key)) return;
    v = node[key].asDouble();
    if (v < 0 || (!allow_zero && v == 0))
      node[key].fail(allow_zero ? "must be >= 0" : "must be > 0");
  };
  positive("pose_rate_hz", r.pose_rate_hz, false);
  if (node.has("time_offset")) r.time_offset = node["time_offset"].asDouble();
  if (node.has("sensor_clock_start")) r.sensor_clock_start = node["sensor_clock_start"].asDouble();
  positive("pass_gap", r.pass_gap, true);
  positive("pose_log_margin", r.pose_log_margin, true);
  if (r.pose_log_margin < 1.0 / r.pose_rate_hz) {
    // The log must start before the first profile and end after the last: one sample at least.
    r.pose_log_margin = 1.0 / r.pose_rate_hz;
  }
  if (node.has("pose_error")) {
    const YamlNode e = node["pose_error"];
    e.expectOnlyKeys({"translation", "rotation"});
    if (e.has("translation")) r.pose_error_translation = e["translation"].asLength();
    if (e.has("rotation")) r.pose_error_rotation = e["rotation"].asAngle();
    if (r.pose_error_translation < 0) e["translation"].fail("must be >= 0");
    if (r.pose_error_rotation < 0) e["rotation"].fail("must be >= 0");
  }
}

Eigen::Matrix3d axesRotation(const YamlNode& node) {
  const YamlNode zn = node["sensor_z"], xn = node["sensor_x"];
  Eigen::Vector3d z = zn.asVector3(), x = xn.asVector3();
  if (z.norm() < 1e-9) zn.fail("must not be zero");
  z.normalize();
  x -= z * z.dot(x);
  if (x.norm() < 1e-6) xn.fail("must not be parallel to sensor_z");
  x.normalize();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

SweepConfig parsePass(const YamlNode& node, std::size_t index) {
  node.expectOnlyKeys({"name", "sweep", "start", "end", "center", "axis", "angle", "speed_mm_s",
                       "sensor_z", "sensor_x", "orientation"});
  SweepConfig sweep;
  sweep.name = node.has("name") ? node["name"].asString() : "pass_" + std::to_string(index);
  if (node.has("name")) checkName(node["name"], sweep.name);
  const std::string kind = node.has("sweep") ? node["sweep"].asString() : "line";
  if (kind == "line")
    sweep.kind = SweepConfig::Kind::Line;
  else if (kind == "arc")
    sweep.kind = SweepConfig::Kind::Arc;
  else
    node["sweep"].fail("expected 'line' or 'arc', got '" + kind + "'");
  const Eigen::Vector3d start = node["start"].asPosition();
  Eigen::Matrix3d R;
  if (node.has("orientation")) {
    if (node.has("sensor_z") || node.has("sensor_x"))
      node["orientation"].fail("give either orientation or sensor_z and sensor_x, not both");
    const auto q = node["orientation"].asDoubles(4);
    try {
      R = makePose(Eigen::Vector3d::Zero(), Eigen::Vector4d(q[0], q[1], q[2], q[3])).linear();
    } catch (const Error& e) {
      node["orientation"].fail(e.message());
    }
  } else {
    R = axesRotation(node);
  }
  sweep.T_world_sensor_start = Pose::Identity();
  sweep.T_world_sensor_start.linear() = R;
  sweep.T_world_sensor_start.translation() = start;
  if (sweep.kind == SweepConfig::Kind::Line) {
    for (const char* k : {"center", "axis", "angle"})
      if (node.has(k)) node[k].fail("only for sweep: arc");
    sweep.end = node["end"].asPosition();
    if ((sweep.end - start).norm() < 1e-9) node["end"].fail("must differ from start");
  } else {
    if (node.has("end")) node["end"].fail("only for sweep: line");
    sweep.center = node["center"].asPosition();
    sweep.axis = node.has("axis") ? node["axis"].asVector3() : Eigen::Vector3d::UnitZ();
    if (sweep.axis.norm() < 1e-9) node["axis"].fail("must not be zero");
    sweep.axis.normalize();
    sweep.angle = node["angle"].asAngle();
    const Eigen::Vector3d r = start - sweep.center;
    if ((r - sweep.axis * sweep.axis.dot(r)).norm() < 1e-6)
      node["center"].fail("the start lies on the axis: the arc has zero radius");
    if (std::abs(sweep.angle) < 1e-9) node["angle"].fail("must not be zero");
  }
  const YamlNode speed = node["speed_mm_s"];
  sweep.speed = speed.asDouble() * 1e-3;
  if (!(sweep.speed > 0)) speed.fail("must be > 0");
  return sweep;
}

}  // namespace

SceneConfig loadSceneConfig(const fs::path& scene_yaml) {
  const YamlNode root = YamlNode::loadFile(scene_yaml);
  root.expectOnlyKeys({"format", "name", "description", "seed", "meshes", "part", "sensor", "robot",
                       "passes", "max_rays"});
  const fs::path base = scene_yaml.parent_path();
  SceneConfig scene;
  scene.file = scene_yaml;
  if (root.has("format") && root["format"].asString() != "cellmap-scene/1")
    root["format"].fail("expected 'cellmap-scene/1'");
  if (root.has("name")) {
    scene.name = root["name"].asString();
    checkName(root["name"], scene.name);
  }
  if (root.has("description")) scene.description = root["description"].asString();
  if (root.has("seed")) {
    const long long seed = root["seed"].asInt();
    if (seed < 0 || seed > 0xFFFFFFFFLL) root["seed"].fail("must be in 0 … 4294967295");
    scene.seed = static_cast<unsigned>(seed);
  }

  const YamlNode meshes = root["meshes"];
  if (!meshes.isMap() || meshes.size() == 0)
    meshes.fail("expected a map of meshes: name -> {file, units, T_world_<name>}");
  for (const auto& name : meshes.keys())
    scene.meshes.push_back(parseMesh(meshes[name], name, base));

  if (root.has("part")) {
    const YamlNode p = root["part"];
    p.expectOnlyKeys({"mesh", "nominal_pose", "process_path"});
    PartConfig part;
    part.mesh = p["mesh"].asString();
    bool found = false;
    for (const auto& m : scene.meshes) found = found || m.name == part.mesh;
    if (!found) p["mesh"].fail("no mesh named '" + part.mesh + "' in meshes");
    if (p.has("nominal_pose")) part.T_world_part_nominal = p["nominal_pose"].asPose();
    if (p.has("process_path")) {
      part.process_path = resolve(base, p["process_path"]);
      if (!isRegularFile(part.process_path))
        p["process_path"].fail("file does not exist: " + part.process_path.string());
    }
    scene.part = part;
  }

  if (root.has("sensor")) parseSensor(root["sensor"], scene);
  if (root.has("robot")) parseRobot(root["robot"], scene.robot);

  const YamlNode passes = root["passes"];
  if (!passes.isSequence() || passes.size() == 0)
    passes.fail("expected a list of one or more passes");
  for (std::size_t i = 0; i < passes.size(); ++i) {
    scene.passes.push_back(parsePass(passes[i], i));
    for (std::size_t j = 0; j < i; ++j)
      if (scene.passes[j].name == scene.passes[i].name)
        passes[i]["name"].fail("two passes are named '" + scene.passes[i].name + "'");
  }

  // The work the scene asks for, counted before any of it is done: a pass of 10 km, or at
  // 1e-9 mm/s, would simulate rays until memory runs out.
  if (root.has("max_rays")) {
    scene.max_rays = root["max_rays"].asDouble();
    if (!(scene.max_rays >= 1.0)) root["max_rays"].fail("must be >= 1");
  }
  const double rate = scene.sensor.profile_rate_hz;
  if (std::isfinite(rate) && rate > 0.0) {
    double rays = 0.0;
    for (std::size_t i = 0; i < scene.passes.size(); ++i) {
      const SweepConfig& p = scene.passes[i];
      const Eigen::Vector3d start = p.T_world_sensor_start.translation();
      double length = (p.end - start).norm();
      if (p.kind == SweepConfig::Kind::Arc) {
        const Eigen::Vector3d r = start - p.center;
        length = std::abs(p.angle) * (r - p.axis * p.axis.dot(r)).norm();
      }
      const double profiles = std::floor(length / p.speed * rate) + 1.0;
      rays += profiles * static_cast<double>(scene.sensor.points_per_profile);
      if (!(rays <= scene.max_rays)) {
        char why[256];
        std::snprintf(why, sizeof why,
                      "the passes up to this one make %.4g rays (%.4g profiles of %zu points "
                      "here), more than max_rays %.4g; shorten or speed up the pass, or raise "
                      "max_rays",
                      rays, profiles, scene.sensor.points_per_profile, scene.max_rays);
        passes[i].fail(why);
      }
    }
  }
  return scene;
}

}  // namespace cellmap::sim
