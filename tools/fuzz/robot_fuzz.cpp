// Fuzzes ROBOT.yaml through loadRobot() beside the shipped cellmap_arm's URDF (copied into the
// scratch folder as arm.urdf, so that `urdf: arm.urdf` leads to a good chain).
#include <fstream>

#include "stages/robot/robot_yaml.hpp"
#include "tools/fuzz/fuzz_support.hpp"

#ifndef CELLMAP_SOURCE_DIR
#error "CELLMAP_SOURCE_DIR: the project root, for the shipped arm.urdf"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool copied = [] {
    std::filesystem::copy_file(
        std::filesystem::path(CELLMAP_SOURCE_DIR) / "datasets/robots/cellmap_arm/arm.urdf",
        cellmap::fuzz::scratch() / "arm.urdf", std::filesystem::copy_options::overwrite_existing);
    return true;
  }();
  (void)copied;
  const auto file = cellmap::fuzz::asFile(cellmap::fuzz::bytes(data, size), "robot.yaml");
  cellmap::fuzz::refusalsAllowed([&] { (void)cellmap::robot::loadRobot(file); });
  return 0;
}
