#include "stages/profiles/dataset.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>

#include "pipeline/core/error.hpp"
#include "pipeline/core/units.hpp"
#include "pipeline/yaml_io.hpp"

namespace cellmap {
namespace fs = std::filesystem;

namespace {

/// A path value relative to the dataset folder; the file must exist and open for reading, so a
/// run stops on it before its first stage (the plan's preflight reads dataset.yaml).
fs::path existingFile(const YamlNode& node, const fs::path& folder) {
  const std::string text = node.asString();
  if (text.empty()) node.fail("expected a file path, got an empty text");
  const fs::path p = fs::path(text).is_absolute() ? fs::path(text) : folder / text;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    node.fail(std::string(fs::exists(p, ec) ? "is not a regular file: " : "file does not exist: ") +
              p.string());
  errno = 0;
  if (!std::ifstream(p, std::ios::binary))
    node.fail("cannot read " + p.string() + ": " + std::strerror(errno != 0 ? errno : EACCES));
  return p;
}

/// "m" or "mm" -> scale to metres.
double lengthUnits(const YamlNode& node) {
  const std::string u = node.asString();
  if (u != "m" && u != "mm") node.fail("expected m or mm, got '" + u + "'");
  return *unitScale(u, Quantity::Length);
}

/// `range: [min, max]`: two lengths, each with its unit, 0 <= min < max.
RangeWindow readRange(const YamlNode& node) {
  if (!node.isSequence() || node.size() != 2)
    node.fail("expected [min, max]: two lengths with units, e.g. [50 mm, 450 mm]");
  double v[2];
  for (std::size_t i = 0; i < 2; ++i) v[i] = node[i].asLength();
  if (!(v[0] >= 0.0 && v[0] < v[1]))
    node.fail("expected 0 <= min < max, got [" + node[0].raw().Scalar() + ", " +
              node[1].raw().Scalar() + "]");
  return RangeWindow{v[0], v[1]};
}

/// Whether `passes:` has a pass of organized profiles (one without `cloud:`), which needs
/// sensor.points_per_profile and calibration.
bool hasProfilePass(const YamlNode& passes) {
  if (!passes.isSequence()) return true;  // readPasses refuses it
  for (std::size_t i = 0; i < passes.size(); ++i)
    if (!passes[i].isMap() || !passes[i].has("cloud")) return true;
  return false;
}

SensorSpec readSensor(const YamlNode& node, bool profile_passes) {
  node.expectOnlyKeys({"vendor", "model", "points_per_profile", "units", "range"});
  SensorSpec s;
  if (node.has("vendor")) s.vendor = node["vendor"].asString();
  if (node.has("model")) s.model = node["model"].asString();
  if (profile_passes || node.has("points_per_profile")) {
    const auto n = node["points_per_profile"];
    const long long ppp = n.asInt();
    if (ppp <= 0) n.fail("must be > 0, got " + std::to_string(ppp));
    s.points_per_profile = static_cast<std::size_t>(ppp);
  }
  s.units = node["units"].asString();
  s.scale_to_m = lengthUnits(node["units"]);
  if (node.has("range")) s.range = readRange(node["range"]);
  return s;
}

CalibrationSpec readCalibration(const YamlNode& node) {
  node.expectOnlyKeys({"poses", "T_flange_sensor", "time_offset"});
  CalibrationSpec c;
  const auto poses = node["poses"];
  const std::string frame = poses.asString();
  if (frame == "flange")
    c.poses = PoseFrame::Flange;
  else if (frame == "sensor")
    c.poses = PoseFrame::Sensor;
  else
    poses.fail("expected flange or sensor, got '" + frame + "'");
  if (node.has("T_flange_sensor")) c.T_flange_sensor = node["T_flange_sensor"].asPose();
  if (c.poses == PoseFrame::Flange && !c.T_flange_sensor)
    node.fail("missing key 'T_flange_sensor': needed when poses: flange");
  if (node.has("time_offset")) {
    const auto t = node["time_offset"];
    if (!t.isScalar()) t.fail("expected a time in s");
    const auto v = parseQuantity(t.raw().Scalar(), Quantity::Time, "s");
    if (!v)
      t.fail("expected a time (a number in s, or with one of " + unitNames(Quantity::Time) +
             "), got '" + t.raw().Scalar() + "'");
    c.time_offset_s = *v;
  }
  return c;
}

/// A world-cloud pass: `cloud`, `origins` and what that kind of origins needs.
CloudPassSpec readCloudPass(const YamlNode& p, const fs::path& folder) {
  CloudPassSpec c;
  c.file = existingFile(p["cloud"], folder);
  const auto origins = p["origins"];
  const std::string kind = origins.asString();
  if (kind == "per_point")
    c.origins = CloudOrigins::PerPoint;
  else if (kind == "trajectory")
    c.origins = CloudOrigins::Trajectory;
  else if (kind == "fixed")
    c.origins = CloudOrigins::Fixed;
  else if (kind == "none")
    c.origins = CloudOrigins::None;
  else
    origins.fail("expected per_point, trajectory, fixed or none, got '" + kind + "'");
  // Each key belongs to one kind of origins: a key the kind ignores would be a silent mistake.
  for (const auto& [key, owner] : {std::pair{"trajectory", CloudOrigins::Trajectory},
                                   {"time_field", CloudOrigins::Trajectory},
                                   {"origin", CloudOrigins::Fixed}})
    if (p.has(key) && c.origins != owner)
      p[key].fail(std::string("applies only to origins: ") + cloudOriginsName(owner) +
                  ", not origins: " + kind);
  if (c.origins == CloudOrigins::Trajectory) {
    c.trajectory = existingFile(p["trajectory"], folder);
    c.time_field = p["time_field"].asString();
    if (c.time_field.empty()) p["time_field"].fail("expected the name of the time field");
  }
  if (c.origins == CloudOrigins::Fixed) {
    const auto o = p["origin"];
    if (!o.isSequence() || o.size() != 3)
      o.fail("expected [x, y, z]: three lengths with units, e.g. [0 m, 0 m, 1.5 m]");
    for (std::size_t k = 0; k < 3; ++k) c.origin_m[static_cast<Eigen::Index>(k)] = o[k].asLength();
  }
  return c;
}

std::vector<PassSpec> readPasses(const YamlNode& node, const fs::path& folder) {
  if (!node.isSequence()) node.fail("expected a list of passes");
  if (node.size() == 0) node.fail("expected at least one pass");
  std::vector<PassSpec> passes;
  std::set<std::string> names;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const auto p = node[i];
    if (p.isMap() && p.has("cloud"))
      p.expectOnlyKeys({"name", "cloud", "origins", "trajectory", "time_field", "origin"});
    else
      p.expectOnlyKeys({"name", "profiles", "stamps", "poses"});
    PassSpec pass;
    pass.name = p["name"].asString();
    if (pass.name.empty() || pass.name.find_first_of("/\\") != std::string::npos ||
        pass.name == "." || pass.name == "..")
      p["name"].fail("expected a folder name, got '" + pass.name + "'");
    if (!names.insert(pass.name).second) p["name"].fail("duplicate pass name '" + pass.name + "'");
    if (p.has("cloud")) {
      pass.cloud = readCloudPass(p, folder);
      passes.push_back(std::move(pass));
      continue;
    }
    pass.profiles = existingFile(p["profiles"], folder);
    pass.stamps = existingFile(p["stamps"], folder);
    pass.poses = existingFile(p["poses"], folder);
    passes.push_back(std::move(pass));
  }
  return passes;
}

PartSpec readPart(const YamlNode& node, const fs::path& folder) {
  node.expectOnlyKeys({"mesh", "units", "nominal_pose"});
  PartSpec part;
  part.mesh = existingFile(node["mesh"], folder);
  if (node.has("units")) {
    part.units = node["units"].asString();
    part.scale_to_m = lengthUnits(node["units"]);
  }
  if (node.has("nominal_pose")) part.nominal_pose = existingFile(node["nominal_pose"], folder);
  return part;
}

}  // namespace

const char* cloudOriginsName(CloudOrigins origins) {
  switch (origins) {
    case CloudOrigins::PerPoint:
      return "per_point";
    case CloudOrigins::Trajectory:
      return "trajectory";
    case CloudOrigins::Fixed:
      return "fixed";
    case CloudOrigins::None:
      return "none";
  }
  return "none";
}

std::optional<std::size_t> Dataset::findPass(const std::string& pass_name) const {
  for (std::size_t i = 0; i < passes.size(); ++i)
    if (passes[i].name == pass_name) return i;
  return std::nullopt;
}

Dataset readDataset(const fs::path& folder_or_yaml) {
  std::error_code ec;
  Dataset d;
  if (fs::is_directory(folder_or_yaml, ec)) {
    d.yaml = folder_or_yaml / "dataset.yaml";
    if (!fs::exists(d.yaml, ec))
      throw InputError("the folder has no dataset.yaml", Location{folder_or_yaml.string(), {}, {}});
  } else {
    d.yaml = folder_or_yaml;
  }
  d.folder = d.yaml.has_parent_path() ? d.yaml.parent_path() : fs::path(".");

  const YamlNode root = YamlNode::loadFile(d.yaml);
  if (!root.isMap()) root.fail("expected a map (a dataset description)");
  root.expectOnlyKeys({"format", "name", "sensor", "calibration", "passes", "part", "process_path",
                       "ground_truth"});
  const auto format = root["format"];
  d.format = format.asString();
  if (d.format != kDatasetFormat)
    format.fail("unsupported format '" + d.format + "'; this reader knows " + kDatasetFormat);
  if (root.has("name")) {
    d.name = root["name"].asString();
  } else {
    d.name = fs::absolute(d.folder, ec).lexically_normal().filename().string();
    if (d.name.empty())
      d.name = fs::absolute(d.folder, ec).lexically_normal().parent_path().filename().string();
  }
  const bool profile_passes = !root.has("passes") || hasProfilePass(root["passes"]);
  d.sensor = readSensor(root["sensor"], profile_passes);
  // Only organized profiles need a hand-eye calibration and a pose frame.
  if (profile_passes || root.has("calibration"))
    d.calibration = readCalibration(root["calibration"]);
  d.passes = readPasses(root["passes"], d.folder);
  if (root.has("part")) d.part = readPart(root["part"], d.folder);
  if (root.has("process_path")) d.process_path = existingFile(root["process_path"], d.folder);
  if (root.has("ground_truth")) d.ground_truth = existingFile(root["ground_truth"], d.folder);
  return d;
}

}  // namespace cellmap
