#include "stages/check/prepared_robot.hpp"

namespace cellmap::check {

PreparedRobot::PreparedRobot(const robot::RobotModel& robot) : robot_(robot) {
  const auto& links = robot.links();
  const int tool = robot.linkIndex(robot::kToolLink);
  const auto add = [&](int l) {
    for (const auto& s : links[static_cast<std::size_t>(l)].shapes)
      parts_.push_back({l, s, collision::prepare(s.geometry)});
  };
  if (tool >= 0) add(tool);
  for (int l = 0; l < static_cast<int>(links.size()); ++l)
    if (l != tool) add(l);
}

const std::string& PreparedRobot::linkName(std::size_t part) const {
  return robot_.links()[static_cast<std::size_t>(parts_[part].link)].name;
}

std::vector<Pose> PreparedRobot::poses(const robot::JointVector& q) const {
  const std::vector<Pose> T_world_link = robot_.linkPoses(q);
  std::vector<Pose> out;
  out.reserve(parts_.size());
  for (const Part& p : parts_)
    out.push_back(T_world_link[static_cast<std::size_t>(p.link)] * p.shape.pose);
  return out;
}

void PreparedRobot::place(const robot::JointVector& q,
                          std::vector<collision::PlacedShape>& placed) const {
  const std::vector<Pose> T_world_shape = poses(q);
  placed.clear();
  placed.reserve(parts_.size());
  for (std::size_t k = 0; k < parts_.size(); ++k)
    placed.push_back(collision::place(parts_[k].geometry, T_world_shape[k]));
}

}  // namespace cellmap::check
