#include "stages/robot/robot_model.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "pipeline/core/error.hpp"

namespace cellmap::robot {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;

/// The values q + 2 pi k within [lower, upper] (a value within 1e-9 of a limit is put on it).
std::vector<double> turnsWithinLimits(double q, const Joint& joint) {
  std::vector<double> out;
  if (joint.type == Joint::Type::Prismatic) {
    if (q >= joint.lower - 1e-9 && q <= joint.upper + 1e-9)
      out.push_back(std::clamp(q, joint.lower, joint.upper));
    return out;
  }
  const int k_lo = static_cast<int>(std::ceil((joint.lower - 1e-9 - q) / kTwoPi));
  const int k_hi = static_cast<int>(std::floor((joint.upper + 1e-9 - q) / kTwoPi));
  for (int k = k_lo; k <= k_hi; ++k)
    out.push_back(std::clamp(q + k * kTwoPi, joint.lower, joint.upper));
  return out;
}

}  // namespace

RobotModel::RobotModel(RobotDescription d)
    : name_(std::move(d.name)),
      joints_(std::move(d.joints)),
      links_(std::move(d.links)),
      tip_(d.tip),
      T_world_base_(d.T_world_base),
      T_tip_tcp_(d.T_tip_tcp),
      opw_(d.opw),
      home_(std::move(d.home)) {
  if (links_.empty()) throw Error("a robot needs at least its base link");
  if (tip_ < 0 || tip_ >= static_cast<int>(links_.size()))
    throw Error("the tip link index is out of range");
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == kToolLink)
      throw Error("a link may not be named '" + kToolLink + "': that name is the tool's");
    if (links_[i].frame < -1 || links_[i].frame >= static_cast<int>(joints_.size()))
      throw Error("link " + links_[i].name + " moves with a chain frame that does not exist");
    for (std::size_t j = 0; j < i; ++j)
      if (links_[i].name == links_[j].name) throw Error("link " + links_[i].name + " twice");
  }
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const Joint& joint = joints_[i];
    const int parent = linkIndex(joint.parent_link);
    const int child = linkIndex(joint.child_link);
    if (parent < 0 || links_[parent].frame != static_cast<int>(i) - 1)
      throw Error("joint " + joint.name + ": its parent link " + joint.parent_link +
                  " is not on the chain before it");
    if (child < 0 || links_[child].frame != static_cast<int>(i) ||
        !links_[child].T_frame_link.isApprox(Pose::Identity()))
      throw Error("joint " + joint.name + ": its child link " + joint.child_link +
                  " is not the link it moves");
    if (!(joint.lower <= joint.upper))
      throw Error("joint " + joint.name + ": lower limit above the upper one");
    joint_parent_.push_back(parent);
  }
  if (home_ && !withinLimits(*home_))
    throw Error("the home configuration needs " + std::to_string(joints_.size()) +
                " joint values within the limits");
  if (opw_) {
    if (joints_.size() != 6) throw Error("OPW kinematics need 6 joints");
    for (const auto& joint : joints_)
      if (joint.type != Joint::Type::Revolute)
        throw Error("OPW kinematics need revolute joints; " + joint.name + " is prismatic");
  }

  // The tool rides on the tip link.
  links_.push_back(Link{kToolLink, links_[tip_].frame, links_[tip_].T_frame_link, d.tool_shapes,
                        links_[tip_].name});

  for (const auto& [a, b] : d.ignore_pairs)
    for (const auto& name : {a, b})
      if (linkIndex(name) < 0) throw Error("self-collision ignore: no link named " + name);
  // A link's parent for adjacency: the nearest ancestor that has shapes.
  const auto solidParent = [&](int link) {
    int at = linkIndex(links_[link].parent);
    for (std::size_t steps = 0; at >= 0 && links_[at].shapes.empty(); ++steps) {
      if (steps > links_.size()) throw Error("the links' parents form a loop");
      at = linkIndex(links_[at].parent);
    }
    return at;
  };
  const auto ignored = [&](const std::string& a, const std::string& b) {
    return std::any_of(d.ignore_pairs.begin(), d.ignore_pairs.end(), [&](const auto& pair) {
      return (pair.first == a && pair.second == b) || (pair.first == b && pair.second == a);
    });
  };
  for (int i = 0; i < static_cast<int>(links_.size()); ++i)
    for (int j = i + 1; j < static_cast<int>(links_.size()); ++j) {
      const Link& a = links_[i];
      const Link& b = links_[j];
      if (a.shapes.empty() || b.shapes.empty() || a.frame == b.frame) continue;
      if (solidParent(i) == j || solidParent(j) == i || ignored(a.name, b.name)) continue;
      collision_pairs_.emplace_back(i, j);
    }
}

int RobotModel::linkIndex(const std::string& name) const {
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == name) return static_cast<int>(i);
  return -1;
}

bool RobotModel::withinLimits(const JointVector& q, double slack) const {
  if (static_cast<std::size_t>(q.size()) != joints_.size()) return false;
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (!(q[i] >= joints_[i].lower - slack && q[i] <= joints_[i].upper + slack)) return false;
  return true;
}

JointVector RobotModel::homeOrZero() const {
  return home_ ? *home_ : JointVector::Zero(static_cast<Eigen::Index>(joints_.size()));
}

void RobotModel::checkJointVector(const JointVector& q) const {
  if (static_cast<std::size_t>(q.size()) != joints_.size())
    throw Error("robot " + name_ + " has " + std::to_string(joints_.size()) +
                " joints, got a joint vector of " + std::to_string(q.size()));
}

std::vector<Pose> RobotModel::chainFrames(const JointVector& q) const {
  checkJointVector(q);
  // frames[0]: the base link; frames[i + 1]: the child side of joint i. All in the base link.
  std::vector<Pose> frames{Pose::Identity()};
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const Joint& joint = joints_[i];
    const Link& parent = links_[joint_parent_[i]];
    Pose motion = Pose::Identity();
    if (joint.type == Joint::Type::Revolute)
      motion.linear() = Eigen::AngleAxisd(q[i], joint.axis).toRotationMatrix();
    else
      motion.translation() = q[i] * joint.axis;
    frames.push_back(frames.back() * parent.T_frame_link * joint.T_parent_joint * motion);
  }
  return frames;
}

std::vector<Pose> RobotModel::linkPoses(const JointVector& q) const {
  const auto frames = chainFrames(q);
  std::vector<Pose> out;
  out.reserve(links_.size());
  for (const auto& link : links_)
    out.push_back(T_world_base_ * frames[link.frame + 1] * link.T_frame_link);
  return out;
}

Pose RobotModel::T_base_tip(const JointVector& q) const {
  const Link& tip = links_[tip_];
  return chainFrames(q)[tip.frame + 1] * tip.T_frame_link;
}

Pose RobotModel::T_world_tip(const JointVector& q) const { return T_world_base_ * T_base_tip(q); }

Pose RobotModel::T_world_tcp(const JointVector& q) const { return T_world_tip(q) * T_tip_tcp_; }

std::vector<WorldShape> RobotModel::worldShapes(const JointVector& q) const {
  const auto poses = linkPoses(q);
  std::vector<WorldShape> out;
  for (std::size_t i = 0; i < links_.size(); ++i)
    for (const auto& shape : links_[i].shapes)
      out.push_back({links_[i].name, {shape.geometry, poses[i] * shape.pose}});
  return out;
}

std::vector<JointVector> RobotModel::inverse(const Pose& T_world_tcp) const {
  if (!opw_)
    throw Error("robot " + name_ +
                " has no inverse kinematics: give its OPW parameters under `kinematics: opw:` in "
                "its ROBOT.yaml");
  const Pose T_base_flange = T_world_base_.inverse() * T_world_tcp * T_tip_tcp_.inverse();
  std::vector<JointVector> out;
  for (const auto& q : opwInverse(*opw_, T_base_flange)) {
    // Every combination of the turns each joint's range allows.
    std::vector<JointVector> partial{JointVector(6)};
    for (int i = 0; i < 6; ++i) {
      std::vector<JointVector> next;
      for (const double value : turnsWithinLimits(q[i], joints_[i]))
        for (JointVector p : partial) {
          p[i] = value;
          next.push_back(p);
        }
      partial = std::move(next);
    }
    for (const auto& p : partial) {
      const bool seen = std::any_of(out.begin(), out.end(), [&](const JointVector& o) {
        return (o - p).cwiseAbs().maxCoeff() < 1e-9;
      });
      if (!seen) out.push_back(p);
    }
  }
  return out;
}

std::pair<double, double> RobotModel::opwAgreement(int samples) const {
  if (!opw_) throw Error("robot " + name_ + " has no OPW parameters to compare");
  std::mt19937 rng(1);
  double max_m = 0.0, max_rad = 0.0;
  for (int s = 0; s < samples; ++s) {
    JointVector q(6);
    for (int i = 0; i < 6; ++i)
      q[i] = std::uniform_real_distribution<double>(joints_[i].lower, joints_[i].upper)(rng);
    const Pose T_urdf = T_base_tip(q);
    const Pose T_opw = opwForward(*opw_, q);
    max_m = std::max(max_m, translationDistance(T_urdf, T_opw));
    max_rad = std::max(max_rad, rotationAngle(T_urdf, T_opw));
  }
  return {max_m, max_rad};
}

const JointVector& nearest(const std::vector<JointVector>& solutions,
                           const JointVector& reference) {
  if (solutions.empty()) throw Error("nearest(): no joint vectors to choose from");
  return *std::min_element(solutions.begin(), solutions.end(),
                           [&](const JointVector& a, const JointVector& b) {
                             return (a - reference).squaredNorm() < (b - reference).squaredNorm();
                           });
}

}  // namespace cellmap::robot
