#include "stages/robot/urdf_chain.hpp"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>

#include "pipeline/core/error.hpp"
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

class UrdfReader {
 public:
  explicit UrdfReader(const fs::path& urdf) : urdf_(urdf) {
    if (!fs::is_regular_file(urdf)) fail("URDF file does not exist");
    model_ = urdf::parseURDFFile(urdf.string());
    if (!model_) fail("not a valid URDF (liburdfdom could not parse it; `check_urdf` says why)");
  }

  [[noreturn]] void fail(const std::string& message, const std::string& key = {}) const {
    throw InputError(message, Location{urdf_.string(), std::nullopt, key});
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
    if (out.axis.norm() < 1e-9) fail("joint " + in.name + " has a zero axis", in.name);
    out.axis.normalize();
    switch (in.type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::PRISMATIC:
        if (!in.limits) fail("joint " + in.name + " has no <limit>", in.name);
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
    if (!fs::is_regular_file(path))
      fail("mesh " + mesh.filename + " does not exist (looked for " + path.string() + ")", key);
    try {
      return readConvexMesh(path, Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z));
    } catch (const InputError& e) {
      // The mesh's own file:line where its reader names one.
      fail(
          "mesh " + (e.where().file.empty() ? path.string() : e.where().str()) + ": " + e.message(),
          key);
    }
  }

  fs::path urdf_;
  urdf::ModelInterfaceSharedPtr model_;
};

}  // namespace

RobotDescription readUrdfChain(const fs::path& urdf, const std::string& base_link,
                               const std::string& tip_link) {
  return UrdfReader(urdf).read(base_link, tip_link);
}

}  // namespace cellmap::robot
