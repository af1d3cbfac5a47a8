// Fuzzes URDF files through readUrdfChain() (every robot cellmap loads): the bytes checked
// before liburdfdom parses them, every value after.
#include "stages/robot/urdf_chain.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = cellmap::fuzz::asFile(cellmap::fuzz::bytes(data, size), "robot.urdf");
  cellmap::fuzz::refusalsAllowed([&] { (void)cellmap::robot::readUrdfChain(file); });
  return 0;
}
