// Fuzzes cellmap's own reader of RobCalibrator profile files (parseScanLine: `scan_line: [...]`
// in OpenCV's YAML dialect), which replaced OpenCV's FileStorage for them.
#include "stages/import/readers.hpp"
#include "tools/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = cellmap::fuzz::bytes(data, size);
  cellmap::fuzz::refusalsAllowed([&] { (void)cellmap::import::parseScanLine(bytes, "p1.yml"); });
  return 0;
}
