// Fuzzes states files (`cellmap check --states`) through readStatesFile() for a 6-axis robot.
#include "stages/check/state_check.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = cellmap::fuzz::asFile(cellmap::fuzz::bytes(data, size), "states.txt");
  cellmap::fuzz::refusalsAllowed(
      [&] { (void)cellmap::check::readStatesFile(file.string(), 6, "arm", 100000); });
  return 0;
}
