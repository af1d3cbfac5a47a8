#include "tests/stages/robot/robot_fixtures.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdint>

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
  // The DERIVED files' own units ("Units: m, rad"), declared so their OPW block is copied as is.
  out << YAML::BeginMap << YAML::Key << "urdf" << YAML::Value
      << (data / (stem + "_collision.urdf")).string() << YAML::Key << "units" << YAML::Value << "m"
      << YAML::Key << "angle_units" << YAML::Value << "rad" << YAML::Key << "kinematics"
      << YAML::Value << YAML::BeginMap << YAML::Key << "opw" << YAML::Value << derived["opw"]
      << YAML::EndMap << YAML::EndMap;
  return writeFile(folder / (robot + ".yaml"), std::string(out.c_str()) + "\n" + extra);
}

fs::path writeStl(const fs::path& path, const std::vector<Eigen::Vector3d>& vertices,
                  const std::vector<std::array<int, 3>>& triangles) {
  std::string bytes(80, ' ');
  const auto put = [&](float v) { bytes.append(reinterpret_cast<const char*>(&v), 4); };
  const auto count = static_cast<std::uint32_t>(triangles.size());
  bytes.append(reinterpret_cast<const char*>(&count), 4);
  for (const auto& t : triangles) {
    const Eigen::Vector3d n =
        (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).normalized();
    for (int k = 0; k < 3; ++k) put(static_cast<float>(n[k]));
    for (const int i : t)
      for (int k = 0; k < 3; ++k) put(static_cast<float>(vertices[i][k]));
    bytes.append(2, '\0');
  }
  return writeFile(path, bytes);
}

collision::ConvexHull unitCube() {
  collision::ConvexHull cube;
  for (int i = 0; i < 8; ++i) cube.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  // Two triangles per face, counter-clockwise seen from outside.
  cube.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                    {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return cube;
}

robot::JointVector randomJoints(const robot::RobotModel& model, std::mt19937& rng) {
  robot::JointVector q(model.dof());
  for (std::size_t i = 0; i < model.dof(); ++i)
    q[i] = std::uniform_real_distribution<double>(model.joints()[i].lower,
                                                  model.joints()[i].upper)(rng);
  return q;
}

}  // namespace cellmap::test
