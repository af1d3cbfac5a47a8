#include "tests/stages/robot/robot_fixtures.hpp"

#include <yaml-cpp/yaml.h>

#include "tests/support/test_support.hpp"

namespace cellmap::test {

namespace fs = std::filesystem;

fs::path cellmapArmYaml() { return sourceDir() / "datasets/robots/cellmap_arm/robot.yaml"; }

fs::path sharedRobotYaml(const std::string& robot, const fs::path& folder,
                         const std::string& extra) {
  const fs::path data = sharedData("robots/" + robot);
  if (data.empty()) return {};
  const std::string stem = robot == "kuka_kr16_2" ? "kr16_2" : "irb2400";
  const YAML::Node derived = YAML::LoadFile((data / (stem + "_kinematics_DERIVED.yaml")).string());
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "urdf" << YAML::Value
      << (data / (stem + "_collision.urdf")).string() << YAML::Key << "kinematics" << YAML::Value
      << YAML::BeginMap << YAML::Key << "opw" << YAML::Value << derived["opw"] << YAML::EndMap
      << YAML::EndMap;
  return writeFile(folder / (robot + ".yaml"), std::string(out.c_str()) + "\n" + extra);
}

robot::JointVector randomJoints(const robot::RobotModel& model, std::mt19937& rng) {
  robot::JointVector q(model.dof());
  for (std::size_t i = 0; i < model.dof(); ++i)
    q[i] = std::uniform_real_distribution<double>(model.joints()[i].lower,
                                                  model.joints()[i].upper)(rng);
  return q;
}

}  // namespace cellmap::test
