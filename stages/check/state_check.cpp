#include "stages/check/state_check.hpp"

#include <algorithm>
#include <sstream>

#include "pipeline/core/error.hpp"
#include "pipeline/core/units.hpp"
#include "pipeline/io/file_bytes.hpp"
#include "stages/collision/fcl_reference.hpp"

namespace cellmap::check {

Query Query::parse(const std::string& text, const Location& where) {
  if (text.find_first_not_of(" \t") == std::string::npos)
    throw ConfigError("expected " + std::string(kWords) + ", got an empty value", where);
  Query q{false, false, false};
  for (std::size_t begin = 0; begin <= text.size();) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    const std::string item = text.substr(begin, end - begin);
    const auto first = item.find_first_not_of(" \t");
    const std::string word = first == std::string::npos
                                 ? ""
                                 : item.substr(first, item.find_last_not_of(" \t") - first + 1);
    if (word == "all") {
      q = Query{};
    } else if (word == "collision") {
      q.collision = true;
    } else if (word == "self") {
      q.self = true;
    } else if (word == "clearance") {
      q.clearance = true;
    } else {
      throw ConfigError("expected " + std::string(kWords) +
                            " (or a comma-separated list of them), got '" + text + "'",
                        where);
    }
    begin = end + 1;
  }
  return q;
}

std::vector<std::string> Query::names() const {
  std::vector<std::string> out;
  if (collision) out.emplace_back("collision");
  if (self) out.emplace_back("self");
  if (clearance) out.emplace_back("clearance");
  return out;
}

std::vector<std::string> Query::skipped() const {
  return Query{!collision, !self, !clearance}.names();
}

struct StateChecker::Fcl {
  explicit Fcl(const octomap::OcTree& map) : tree(map) {}
  collision::FclOctree tree;
};

std::string Query::skippedText() const {
  std::string out;
  for (const auto& name : skipped()) out += (out.empty() ? "" : ", ") + name;
  return out;
}

StateChecker::StateChecker(const robot::RobotModel& robot, const octomap::OcTree& map,
                           StateCheckOptions options)
    : robot_(robot), options_(options), prepared_(robot), collider_(map), self_(robot) {
  if (options_.fcl_cross_check) fcl_ = std::make_unique<Fcl>(map);
}

StateChecker::~StateChecker() = default;

StateCheck StateChecker::check(const robot::JointVector& q) const {
  if (static_cast<std::size_t>(q.size()) != robot_.dof())
    throw Error("expected " + std::to_string(robot_.dof()) + " joint values for " + robot_.name() +
                ", got " + std::to_string(q.size()));
  StateCheck r;
  r.query = options_.query;
  r.within_limits = robot_.withinLimits(q, 1e-9);
  std::vector<collision::PlacedShape> placed;
  if (options_.query.collision || options_.query.clearance) prepared_.place(q, placed);
  const auto& parts = prepared_.parts();
  if (options_.query.collision) {
    const collision::CollisionResult hit = collider_.collides(placed);
    r.collides = hit.collides;
    if (hit.collides) {
      r.link = prepared_.linkName(static_cast<std::size_t>(hit.shape_index));
      r.voxel = hit.voxel;
    }
    if (fcl_) {
      // The reference, asked as FCL's users do: the geometry made per query (slow, opt-in).
      const std::vector<Pose> T_world_shape = prepared_.poses(q);
      bool any = false;
      for (std::size_t k = 0; k < parts.size() && !any; ++k)
        any = fcl_->tree.collides(collision::Shape{parts[k].shape.geometry, T_world_shape[k]});
      r.fcl_collides = any;
    }
  }
  if (options_.query.self) {
    const robot::SelfCollision self = self_.check(q, true);
    if (self.collides()) r.self_collision = self.colliding.front();
  }
  if (options_.query.clearance) {
    for (std::size_t k = 0; k < placed.size(); ++k) {
      ++r.clearance_shapes;
      const double limit = r.clearance_m ? *r.clearance_m : options_.max_clearance_m;
      const collision::ClearanceResult c = collider_.clearance(placed[k], limit);
      if (c.found && (!r.clearance_m || c.distance_m < *r.clearance_m)) {
        r.clearance_m = c.distance_m;
        r.clearance_link = prepared_.linkName(k);
      }
    }
  }
  return r;
}

}  // namespace cellmap::check

namespace cellmap::check {

robot::JointVector parseJointVector(const std::vector<std::string>& values, const Location& where,
                                    const std::string& bare_unit) {
  robot::JointVector q(static_cast<Eigen::Index>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (bare_unit.empty() && isBareNumber(values[i]))
      throw ConfigError(
          "joint " + std::to_string(i + 1) + ": " + bareNumberHint(values[i], Quantity::Angle),
          where);
    const auto v = parseQuantity(values[i], Quantity::Angle, bare_unit);
    if (!v)
      throw ConfigError("joint " + std::to_string(i + 1) +
                            ": expected an angle (degrees, or with "
                            "a unit: 1.2 rad), got '" +
                            values[i] + "'",
                        where);
    q[static_cast<Eigen::Index>(i)] = *v;
  }
  return q;
}

std::vector<std::string> splitJointValues(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  std::stringstream in(text);
  const bool commas = text.find(',') != std::string::npos;
  while (commas ? static_cast<bool>(std::getline(in, item, ',')) : static_cast<bool>(in >> item))
    if (item.find_first_not_of(" \t\r") != std::string::npos) out.push_back(item);
  return out;
}

robot::JointVector parseJointText(const std::string& text, std::size_t dof,
                                  const std::string& robot_name, const Location& where) {
  const robot::JointVector q = parseJointVector(splitJointValues(text), where);
  if (static_cast<std::size_t>(q.size()) != dof)
    throw ConfigError("expected " + std::to_string(dof) + " joint values for " + robot_name +
                          ", got " + std::to_string(q.size()),
                      where);
  return q;
}

std::vector<WrittenState> readStatesFile(const std::string& file, std::size_t dof,
                                         const std::string& robot_name, std::size_t max_states) {
  const std::string text = io::readFileBytes(file, "states file", std::uintmax_t{64} << 20);
  std::vector<WrittenState> states;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    for (const char c : line)
      if ((static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r') || c == 0x7F)
        throw InputError("holds a control character; expected joint values (degrees)",
                         Location{file, n, {}});
    line = line.substr(0, line.find('#'));
    if (line.find_first_not_of(" \t\r,") == std::string::npos) continue;
    if (states.size() >= max_states)
      throw InputError("holds more than " + std::to_string(max_states) +
                           " states (--max-poses); split the file or raise --max-poses",
                       Location{file, n, {}});
    states.push_back({"line " + std::to_string(n), splitJointValues(line),
                      parseJointText(line, dof, robot_name, Location{file, n, {}})});
  }
  if (states.empty())
    throw InputError("no joint vector in the file", Location{file, std::nullopt, {}});
  return states;
}

}  // namespace cellmap::check
