#include "stages/robot/urdf_chain.hpp"

#include <console_bridge/console.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

#include "pipeline/core/error.hpp"
#include "pipeline/core/file_status.hpp"
#include "pipeline/io/file_bytes.hpp"
#include "stages/robot/convex_mesh.hpp"

namespace cellmap::robot {

namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

Pose toPose(const urdf::Pose& p) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

bool movable(const urdf::Joint& joint) { return joint.type != urdf::Joint::FIXED; }

/// What liburdfdom says while it parses (it logs through console_bridge): its first error goes
/// into cellmap's one error line instead of onto stderr.
class UrdfLog final : public console_bridge::OutputHandler {
 public:
  UrdfLog() { console_bridge::useOutputHandler(this); }
  ~UrdfLog() override { console_bridge::restorePreviousOutputHandler(); }
  UrdfLog(const UrdfLog&) = delete;
  UrdfLog& operator=(const UrdfLog&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && error.empty()) error = text;
  }
  std::string error;
};

bool finite(const urdf::Vector3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool finite(const urdf::Pose& p) {
  return finite(p.position) && std::isfinite(p.rotation.x) && std::isfinite(p.rotation.y) &&
         std::isfinite(p.rotation.z) && std::isfinite(p.rotation.w);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// The 1-based line of `<element ... name="NAME"` in the URDF text, if it is there.
std::optional<int> lineOf(const std::string& text, const std::string& element,
                          const std::string& name) {
  for (const char q : {'"', '\''}) {
    const std::string attribute = std::string("name=") + q + name + q;
    for (auto at = text.find(attribute); at != std::string::npos;
         at = text.find(attribute, at + 1)) {
      const auto open = text.rfind('<', at);
      if (open == std::string::npos || text.compare(open + 1, element.size(), element) != 0)
        continue;
      return 1 + static_cast<int>(std::count(text.begin(), text.begin() + open, '\n'));
    }
  }
  return std::nullopt;
}

class UrdfReader {
 public:
  explicit UrdfReader(const fs::path& urdf) : urdf_(urdf) {
    if (!isRegularFile(urdf)) fail("URDF file does not exist");
    // The bytes checked before liburdfdom (TinyXML) sees them.
    text_ = io::readFileBytes(urdf, "URDF file", kMaxUrdfBytes);
    int line = 1;
    for (const char ch : text_) {
      const auto c = static_cast<unsigned char>(ch);
      if (c == '\n') ++line;
      if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F)
        throw InputError(
            "holds a control character (byte " + std::to_string(c) + "); a URDF is XML text",
            Location{urdf_.string(), line, {}});
    }
    refuseJointCycles();
    {
      UrdfLog log;
      model_ = urdf::parseURDF(text_);
      // liburdfdom drops a geometry it cannot read (radius="nan") with an error logged and
      // still returns a model: whatever it reports as an error is a refusal here.
      if (!model_ || !log.error.empty())
        fail("not a valid URDF" + (log.error.empty() ? std::string() : ": " + log.error));
    }
    validate();
  }

  [[noreturn]] void fail(const std::string& message, const std::string& key = {},
                         std::optional<int> line = std::nullopt) const {
    throw InputError(message, Location{urdf_.string(), line, key});
  }

  /// The link the key `role` (base_link, tip_link) names.
  urdf::LinkConstSharedPtr link(const std::string& name, const std::string& role) const {
    auto found = model_->getLink(name);
    if (!found) {
      std::string names;
      for (const auto& [n, l] : model_->links_) names += (names.empty() ? "" : ", ") + n;
      fail("the URDF has no link named '" + name + "'; its links: " + names, role);
    }
    return found;
  }

  /// The leaf below `base` reached through the most movable joints (then the most joints).
  urdf::LinkConstSharedPtr defaultTip(const urdf::LinkConstSharedPtr& base) const {
    struct Best {
      urdf::LinkConstSharedPtr link;
      int movable = -1, depth = -1, ties = 0;
    } best;
    const auto visit = [&](const auto& self, const urdf::LinkConstSharedPtr& at, int moving,
                           int depth) -> void {
      if (at->child_links.empty()) {
        if (moving > best.movable || (moving == best.movable && depth > best.depth))
          best = {at, moving, depth, 0};
        else if (moving == best.movable && depth == best.depth)
          ++best.ties;
      }
      for (const auto& child : at->child_links)
        self(self, child, moving + (movable(*child->parent_joint) ? 1 : 0), depth + 1);
    };
    visit(visit, base, 0, 0);
    if (best.ties > 0)
      fail("two chains below " + base->name + " are equally long; name the tip link", "tip_link");
    return best.link;
  }

  RobotDescription read(const std::string& base_name, const std::string& tip_name) {
    const auto base = base_name.empty() ? model_->getRoot() : link(base_name, "base_link");
    const auto tip = tip_name.empty() ? defaultTip(base) : link(tip_name, "tip_link");
    // The chain: walk up from the tip to the base.
    std::vector<urdf::LinkConstSharedPtr> chain{tip};
    while (chain.back() != base) {
      const auto parent = chain.back()->getParent();
      if (!parent)
        fail("the tip link " + tip->name + " does not hang below " + base->name, "tip_link");
      chain.push_back(parent);
    }
    std::reverse(chain.begin(), chain.end());

    RobotDescription d;
    d.name = model_->getName();
    for (std::size_t i = 0; i < chain.size(); ++i) {
      Link link{chain[i]->name, -1, Pose::Identity(), {}, i > 0 ? chain[i - 1]->name : ""};
      if (i > 0) {
        const urdf::Joint& joint = *chain[i]->parent_joint;
        const Link& parent = d.links[linkOf(d, chain[i - 1]->name)];
        if (movable(joint)) {
          d.joints.push_back(chainJoint(joint));
          link.frame = static_cast<int>(d.joints.size()) - 1;
        } else {
          link.frame = parent.frame;
          link.T_frame_link = parent.T_frame_link * toPose(joint.parent_to_joint_origin_transform);
        }
      }
      link.shapes = shapes(*chain[i]);
      d.links.push_back(std::move(link));
      if (chain[i] == tip) d.tip = static_cast<int>(d.links.size()) - 1;
    }
    // Side branches ride on the chain link they hang from.
    for (std::size_t i = 0; i < chain.size(); ++i)
      for (const auto& child : chain[i]->child_links)
        if (i + 1 >= chain.size() || child != chain[i + 1])
          addBranch(d, d.links[linkOf(d, chain[i]->name)], child);
    return d;
  }

 private:
  static int linkOf(const RobotDescription& d, const std::string& name) {
    for (std::size_t i = 0; i < d.links.size(); ++i)
      if (d.links[i].name == name) return static_cast<int>(i);
    return -1;
  }

  Joint chainJoint(const urdf::Joint& in) const {
    Joint out;
    out.name = in.name;
    out.parent_link = in.parent_link_name;
    out.child_link = in.child_link_name;
    out.T_parent_joint = toPose(in.parent_to_joint_origin_transform);
    out.axis = Eigen::Vector3d(in.axis.x, in.axis.y, in.axis.z);
    if (out.axis.norm() < 1e-9)
      fail("joint " + in.name + " has a zero axis", in.name, lineOf(text_, "joint", in.name));
    out.axis.normalize();
    switch (in.type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::PRISMATIC:
        if (!in.limits)
          fail("joint " + in.name + " has no <limit>", in.name, lineOf(text_, "joint", in.name));
        out.type =
            in.type == urdf::Joint::REVOLUTE ? Joint::Type::Revolute : Joint::Type::Prismatic;
        out.lower = in.limits->lower;
        out.upper = in.limits->upper;
        break;
      case urdf::Joint::CONTINUOUS:
        out.lower = -kPi;
        out.upper = kPi;
        break;
      default:
        fail("joint " + in.name + " is planar or floating; a serial chain has revolute, " +
                 "continuous, prismatic and fixed joints",
             in.name);
    }
    return out;
  }

  void addBranch(RobotDescription& d, const Link& parent, const urdf::LinkConstSharedPtr& at) {
    const urdf::Joint& joint = *at->parent_joint;
    Pose T_frame_link = parent.T_frame_link * toPose(joint.parent_to_joint_origin_transform);
    if (movable(joint)) {
      const Joint held = chainJoint(joint);
      const double q = std::clamp(0.0, held.lower, held.upper);
      Pose motion = Pose::Identity();
      if (held.type == Joint::Type::Revolute)
        motion.linear() = Eigen::AngleAxisd(q, held.axis).toRotationMatrix();
      else
        motion.translation() = q * held.axis;
      T_frame_link = T_frame_link * motion;
    }
    d.links.push_back(Link{at->name, parent.frame, T_frame_link, shapes(*at), parent.name});
    const Link placed = d.links.back();
    for (const auto& child : at->child_links) addBranch(d, placed, child);
  }

  std::vector<collision::Shape> shapes(const urdf::Link& link) const {
    std::vector<collision::Shape> out;
    for (const auto& collision : link.collision_array) {
      if (!collision || !collision->geometry) continue;
      const Pose T_link_shape = toPose(collision->origin);
      const urdf::Geometry& g = *collision->geometry;
      switch (g.type) {
        case urdf::Geometry::SPHERE:
          out.push_back(
              {collision::Sphere{static_cast<const urdf::Sphere&>(g).radius}, T_link_shape});
          break;
        case urdf::Geometry::BOX: {
          const auto& dim = static_cast<const urdf::Box&>(g).dim;
          out.push_back({collision::Box{Eigen::Vector3d(dim.x, dim.y, dim.z)}, T_link_shape});
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& c = static_cast<const urdf::Cylinder&>(g);
          out.push_back({cylinderPrism(c.radius, c.length), T_link_shape});
          break;
        }
        case urdf::Geometry::MESH:
          out.push_back({mesh(link.name, static_cast<const urdf::Mesh&>(g)), T_link_shape});
          break;
      }
    }
    return out;
  }

  collision::ConvexHull mesh(const std::string& link, const urdf::Mesh& mesh) const {
    std::string name = mesh.filename;
    const std::string key = link + ".collision.mesh";
    if (name.rfind("package://", 0) == 0)
      fail("mesh " + name +
               ": package:// paths need a ROS workspace; write the path relative to the URDF",
           key);
    if (name.rfind("file://", 0) == 0) name = name.substr(7);
    fs::path path(name);
    if (path.is_relative()) path = urdf_.parent_path() / path;
    if (!isRegularFile(path))
      fail("mesh " + mesh.filename + " does not exist (looked for " + path.string() + ")", key,
           lineOf(text_, "link", link));
    try {
      return readConvexMesh(path, Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z));
    } catch (const InputError& e) {
      // The mesh's own file:line where its reader names one.
      fail(
          "mesh " + (e.where().file.empty() ? path.string() : e.where().str()) + ": " + e.message(),
          key);
    }
  }

  /// The joints' parent and child links as the text names them (comments left out), refused on
  /// a cycle before liburdfdom sees them: its tree of shared pointers leaks one (a link that is
  /// its own parent, found by fuzzing).
  void refuseJointCycles() const {
    std::string text = text_;
    for (auto a = text.find("<!--"); a != std::string::npos; a = text.find("<!--", a)) {
      const auto b = text.find("-->", a + 4);
      text.erase(a, b == std::string::npos ? std::string::npos : b + 3 - a);
    }
    const auto attribute = [&](std::size_t from, std::size_t to, const char* tag) {
      const auto at = text.find(tag, from);
      if (at == std::string::npos || at >= to) return std::string();
      const auto key = text.find("link=", at);
      if (key == std::string::npos || key + 6 >= to) return std::string();
      const char quote = text[key + 5];
      const auto end = text.find(quote, key + 6);
      if (end == std::string::npos || end >= to) return std::string();
      return text.substr(key + 6, end - key - 6);
    };
    std::map<std::string, std::string> parent_of;
    for (auto at = text.find("<joint"); at != std::string::npos; at = text.find("<joint", at + 1)) {
      const auto end = std::min(text.find("</joint>", at), text.size());
      const std::string parent = attribute(at, end, "<parent");
      const std::string child = attribute(at, end, "<child");
      if (parent.empty() || child.empty()) continue;
      if (parent == child)
        fail("link " + child + " is its own parent; a robot's links are a tree", "link " + child,
             lineOf(text_, "link", child));
      if (!parent_of.emplace(child, parent).second)
        fail("link " + child + " is the child of two joints; a robot's links are a tree",
             "link " + child, lineOf(text_, "link", child));
    }
    for (const auto& [child, parent] : parent_of) {
      std::string at = parent;
      for (std::size_t step = 0; step <= parent_of.size(); ++step) {
        if (at == child)
          fail("the joints form a cycle through link " + child + "; a robot's links are a tree",
               "link " + child, lineOf(text_, "link", child));
        const auto up = parent_of.find(at);
        if (up == parent_of.end()) break;
        at = up->second;
      }
    }
  }

  /// Every link's collision geometry and every joint's numbers, whether on the chain or not: a
  /// URDF that says a negative radius or a NaN origin is refused, not checked against.
  void validate() const {
    if (model_->links_.size() > kMaxLinks)
      fail("has " + std::to_string(model_->links_.size()) +
           " links; cellmap reads a robot of at "
           "most " +
           std::to_string(kMaxLinks));
    // Every link hangs below the root: a joint cycle or a second tree leaves links unreached.
    std::size_t reached = 0;
    std::vector<urdf::LinkConstSharedPtr> todo{model_->getRoot()};
    std::set<std::string> seen;
    while (!todo.empty()) {
      const auto at = todo.back();
      todo.pop_back();
      if (!at || !seen.insert(at->name).second) continue;
      ++reached;
      for (const auto& child : at->child_links) todo.push_back(child);
    }
    if (reached != model_->links_.size())
      for (const auto& [name, link] : model_->links_)
        if (seen.count(name) == 0)
          fail("link " + name + " is not below the root link " + model_->getRoot()->name +
                   " (its joints form a cycle, or it belongs to another tree)",
               "link " + name, lineOf(text_, "link", name));
    std::size_t elements = 0;
    for (const auto& [name, link] : model_->links_) {
      const std::string key = "link " + name;
      const std::string link_name = name;  // a structured binding cannot be captured (C++17)
      const auto bad = [&](const std::string& why) {
        fail(why, key, lineOf(text_, "link", link_name));
      };
      for (const auto& collision : link->collision_array) {
        if (!collision || !collision->geometry) bad("a <collision> without a <geometry>");
        if (++elements > kMaxCollisionElements)
          fail("has more than " + std::to_string(kMaxCollisionElements) +
               " collision elements; cellmap reads fewer");
        if (!finite(collision->origin)) bad("a collision origin is not finite");
        const urdf::Geometry& g = *collision->geometry;
        switch (g.type) {
          case urdf::Geometry::SPHERE: {
            const double r = static_cast<const urdf::Sphere&>(g).radius;
            if (!positive(r)) bad("collision sphere radius must be > 0, got " + number(r));
            break;
          }
          case urdf::Geometry::BOX: {
            const auto& d = static_cast<const urdf::Box&>(g).dim;
            if (!positive(d.x) || !positive(d.y) || !positive(d.z))
              bad("collision box size must be > 0 on every axis, got " + number(d.x) + " " +
                  number(d.y) + " " + number(d.z));
            break;
          }
          case urdf::Geometry::CYLINDER: {
            const auto& c = static_cast<const urdf::Cylinder&>(g);
            if (!positive(c.radius) || !positive(c.length))
              bad("collision cylinder radius and length must be > 0, got " + number(c.radius) +
                  " and " + number(c.length));
            break;
          }
          case urdf::Geometry::MESH: {
            const auto& m = static_cast<const urdf::Mesh&>(g);
            if (m.filename.empty()) bad("a collision mesh has no filename");
            if (!finite(m.scale) || m.scale.x == 0.0 || m.scale.y == 0.0 || m.scale.z == 0.0)
              bad("collision mesh scale must be finite and non-zero, got " + number(m.scale.x) +
                  " " + number(m.scale.y) + " " + number(m.scale.z));
            break;
          }
        }
      }
    }
    for (const auto& [name, joint] : model_->joints_) {
      const std::string key = "joint " + name;
      const std::string joint_name = name;
      const auto bad = [&](const std::string& why) {
        fail(why, key, lineOf(text_, "joint", joint_name));
      };
      if (!finite(joint->parent_to_joint_origin_transform)) bad("its origin is not finite");
      if (!finite(joint->axis)) bad("its axis is not finite");
      if (joint->limits &&
          (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::PRISMATIC)) {
        const double lo = joint->limits->lower, hi = joint->limits->upper;
        if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi)
          bad("its <limit> must have finite lower <= upper, got lower " + number(lo) + ", upper " +
              number(hi));
      }
    }
  }

  static constexpr std::uintmax_t kMaxUrdfBytes = 16u << 20;
  static constexpr std::size_t kMaxLinks = 256;
  static constexpr std::size_t kMaxCollisionElements = 4096;

  fs::path urdf_;
  std::string text_;
  urdf::ModelInterfaceSharedPtr model_;
};

}  // namespace

RobotDescription readUrdfChain(const fs::path& urdf, const std::string& base_link,
                               const std::string& tip_link) {
  return UrdfReader(urdf).read(base_link, tip_link);
}

}  // namespace cellmap::robot
