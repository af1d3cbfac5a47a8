// Fuzzes part pose files (render --pose, localize --initial/--nominal, localize.icp's nominal)
// through readPartPose().
#include "pipeline/yaml_io.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = cellmap::fuzz::asFile(cellmap::fuzz::bytes(data, size), "pose.yaml");
  cellmap::fuzz::refusalsAllowed([&] { (void)cellmap::readPartPose(file, 1e-3); });
  return 0;
}
