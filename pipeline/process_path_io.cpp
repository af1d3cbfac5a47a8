#include "pipeline/process_path_io.hpp"

#include <cmath>
#include <sstream>

#include "pipeline/atomic_file.hpp"
#include "pipeline/yaml_io.hpp"

namespace cellmap {

ProcessPath readProcessPath(const std::filesystem::path& file) {
  const YamlNode root = YamlNode::loadFile(file);
  if (!root.isMap()) root.fail("a process path must be a map with frame, units and waypoints");
  root.expectOnlyKeys({"frame", "units", "waypoints"});
  ProcessPath path;
  const std::string frame = root["frame"].asString();
  if (frame == "part") {
    path.frame = ProcessPath::Frame::Part;
  } else if (frame == "world") {
    path.frame = ProcessPath::Frame::World;
  } else {
    root["frame"].fail("expected part or world, got '" + frame + "'");
  }
  // The coordinates' unit is declared: a path in m read as mm (or the reverse) is 1000x off
  // and would still build a Multimap (README "Units").
  if (!root.has("units"))
    root.fail("a process path declares the unit of its coordinates: add units: m or units: mm");
  double scale = 1.0;
  {
    const std::string units = root["units"].asString();
    if (units == "mm") {
      scale = 1e-3;
    } else if (units != "m") {
      root["units"].fail("expected m or mm, got '" + units + "'");
    }
  }
  const YamlNode list = root["waypoints"];
  if (!list.isSequence() || list.size() == 0) list.fail("expected a non-empty list of waypoints");
  if (list.size() > kMaxWaypoints)
    list.fail("holds " + std::to_string(list.size()) + " waypoints; a path may have at most " +
              std::to_string(kMaxWaypoints));
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YamlNode w = list[i];
    w.expectOnlyKeys({"position", "orientation", "tolerance"});
    Waypoint wp;
    wp.position = w["position"].asPosition(scale);
    if (w.has("orientation")) {
      const auto q = w["orientation"].asDoubles(4);
      const Eigen::Vector4d v(q[0], q[1], q[2], q[3]);
      if (v.norm() < 1e-9) w["orientation"].fail("quaternion has zero length");
      wp.orientation = Eigen::Quaterniond(v[3], v[0], v[1], v[2]).normalized();
    }
    if (w.has("tolerance")) {
      wp.tolerance_m = w["tolerance"].asLength(scale == 1.0 ? "m" : "mm");
      if (!(wp.tolerance_m >= 0)) w["tolerance"].fail("must be >= 0");
    }
    path.waypoints.push_back(wp);
  }
  return path;
}

void writeProcessPath(const ProcessPath& path, const std::filesystem::path& file) {
  std::ostringstream out;
  out.precision(10);
  out << "frame: " << frameName(path.frame) << "\nunits: m\nwaypoints:\n";
  for (const auto& w : path.waypoints) {
    out << "  - {position: [" << w.position.x() << ", " << w.position.y() << ", " << w.position.z()
        << "]";
    if (w.orientation) {
      const auto& q = *w.orientation;
      out << ", orientation: [" << q.x() << ", " << q.y() << ", " << q.z() << ", " << q.w() << "]";
    }
    if (w.tolerance_m > 0) out << ", tolerance: " << w.tolerance_m;
    out << "}\n";
  }
  writeTextAtomically(file, out.str());
}

}  // namespace cellmap
